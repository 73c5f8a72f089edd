/* main.c - swiftsph's command line (SWIFT's flags where SWIFT has them).
 *
 *   swiftsph [options] [PARAMS.yml]
 *
 * Everything the user gives is checked before the first step; a problem is
 * one line on stderr naming the option, key, file or value, and exit
 * status 1.
 *
 * Under mpirun every rank runs this; a rank that fails prints its message
 * and ends the whole run (MPI_Abort), so that no rank waits for it. */
#define _POSIX_C_SOURCE 200809L /* getopt_long's declarations */
#include <getopt.h>
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app/app.h"
#include "io/build_info.h"
#include "kernel/kernel.h"
#include "scenes/scenes.h"

static void usage(FILE *out) {
  fprintf(out,
          "Usage: swiftsph [options] [PARAMS.yml]\n\n"
          "  --scene NAME          built-in initial conditions: %s\n"
          "  --hydro               run hydrodynamics (scenes enable it)\n"
          "  --self-gravity        run self-gravity (scenes enable it)\n"
          "  --gravity-force-checks N\n"
          "                        exact forces of every N-th particle by ID\n"
          "                        on steps where all are active\n"
          "  --write-ics FILE      write the particles as a SWIFT/Gadget HDF5\n"
          "                        IC file and stop (no step runs)\n"
          "  -t, --threads N       worker threads (default: all cores)\n"
          "  -n, --steps N         stop after N steps\n"
          "  -P, --param S:k:v     set parameter S:k to v (repeatable)\n"
          "  -y, --task-dumps N    write task timings every N steps\n"
          "  -h, --help            this text and the parameters\n"
          "      --version         print the version\n\n",
          scene_names());
}

static int parse_int(const char *opt, const char *s, long long lo, long long *v) {
  char *end;
  long long x = strtoll(s, &end, 10);
  if (*s == '\0' || *end != '\0' || x < lo) {
    fprintf(stderr, "swiftsph: %s: '%s' is not an integer >= %lld\n", opt, s, lo);
    return -1;
  }
  *v = x;
  return 0;
}

static void print_help(void) {
  usage(stdout);
  int count;
  const struct param_spec *table = app_parameter_table(&count);
  struct params *p = params_create(table, count);
  if (p) params_print_help(p, stdout);
  params_destroy(p);
}

enum {
  OPT_SCENE = 256,
  OPT_HYDRO,
  OPT_GRAVITY,
  OPT_FORCE_CHECKS,
  OPT_WRITE_ICS,
  OPT_VERSION
};

/* Returns 0 to run, 1 to exit successfully (help, version), -1 on error. */
static int parse_args(int argc, char **argv, struct app_options *o) {
  static const struct option longopts[] = {
      {"scene", required_argument, NULL, OPT_SCENE},
      {"hydro", no_argument, NULL, OPT_HYDRO},
      {"self-gravity", no_argument, NULL, OPT_GRAVITY},
      {"gravity-force-checks", required_argument, NULL, OPT_FORCE_CHECKS},
      {"write-ics", required_argument, NULL, OPT_WRITE_ICS},
      {"threads", required_argument, NULL, 't'},
      {"steps", required_argument, NULL, 'n'},
      {"param", required_argument, NULL, 'P'},
      {"task-dumps", required_argument, NULL, 'y'},
      {"help", no_argument, NULL, 'h'},
      {"version", no_argument, NULL, OPT_VERSION},
      {NULL, 0, NULL, 0}};
  long long v;
  int c;
  while ((c = getopt_long(argc, argv, "t:n:P:y:h", longopts, NULL)) != -1) {
    switch (c) {
      case OPT_SCENE: o->scene = optarg; break;
      case OPT_HYDRO: o->hydro = 1; break;
      case OPT_GRAVITY: o->self_gravity = 1; break;
      case OPT_FORCE_CHECKS:
        if (parse_int("--gravity-force-checks", optarg, 1, &v)) return -1;
        o->force_checks = v;
        break;
      case OPT_WRITE_ICS: o->write_ics = optarg; break;
      case 't':
        if (parse_int("--threads", optarg, 1, &v)) return -1;
        o->threads = (int)v;
        break;
      case 'n':
        if (parse_int("--steps", optarg, 0, &v)) return -1;
        o->max_steps = v;
        break;
      case 'P': o->overrides[o->override_count++] = optarg; break;
      case 'y':
        if (parse_int("--task-dumps", optarg, 0, &v)) return -1;
        o->task_dumps = (int)v;
        break;
      case 'h': print_help(); return 1;
      case OPT_VERSION:
        printf("swiftsph %s (git %s, libquicksched %s)\n", build_info()->version,
               build_info()->git_revision, qsched_version());
        return 1;
      default: return -1; /* getopt printed the problem */
    }
  }
  if (optind < argc) o->param_file = argv[optind++];
  if (optind < argc) {
    fprintf(stderr, "swiftsph: unexpected argument '%s' (one parameter file "
                    "at most)\n", argv[optind]);
    return -1;
  }
  if (!o->scene && !o->param_file) {
    fprintf(stderr, "swiftsph: nothing to run: give a parameter file or "
                    "--scene NAME (%s); see --help\n", scene_names());
    return -1;
  }
  return 0;
}

/* MPI with threads that may all call it (libquicksched's send and
 * receive tasks run on any thread); serialized calls are enough too. */
static int start_mpi(int *argc, char ***argv) {
  int provided = MPI_THREAD_SINGLE;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_MULTIPLE, &provided) != MPI_SUCCESS) {
    fprintf(stderr, "swiftsph: MPI_Init_thread failed\n");
    return -1;
  }
  return 0;
}

static int nr_ranks(void) {
  int n = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

int main(int argc, char **argv) {
  if (start_mpi(&argc, &argv)) return 1;
  const char **overrides = calloc(argc, sizeof *overrides);
  long cores = sysconf(_SC_NPROCESSORS_ONLN);
  struct app_options o = {.threads = cores > 0 ? (int)cores : 1,
                          .max_steps = -1,
                          .overrides = overrides};
  struct app_run run;
  memset(&run, 0, sizeof run);
  struct sph_error e = {{0}};
  int rc = overrides ? parse_args(argc, argv, &o) : -1;
  if (rc == 0) {
    if (app_load_parameters(&o, &run, &e) ||
        (o.write_ics ? app_make_particles(&o, &run, &e) ||
                           app_write_ics(&run.engine, o.write_ics, &e)
                     : app_setup(&o, &run, &e) || app_run_steps(&o, &run, &e))) {
      fprintf(stderr, "swiftsph: %s\n", e.msg);
      rc = -1;
    }
    app_free(&run);
  }
  free(overrides);
  if (rc < 0 && nr_ranks() > 1) {
    fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Finalize();
  return rc < 0 ? 1 : 0;
}
