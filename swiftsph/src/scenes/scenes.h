/* scenes.h - initial conditions built in memory (--scene NAME).
 *
 * A scene names the physics it needs, sets its parameter defaults (its own
 * Scene:* keys and whatever it needs elsewhere: end time, outputs, box
 * periodicity), and builds the particles from the validated parameters. */
#ifndef SWIFTSPH_SCENES_H
#define SWIFTSPH_SCENES_H

#include <stddef.h>

#include "error.h"
#include "gravity/gpart.h"
#include "hydro/part.h"

struct params;

struct scene_particles {
  double box[3];
  int periodic;
  size_t count;
  struct part *parts; /* x, v, mass, u, h, id set; malloc'ed */
  size_t gcount;
  struct gpart *gparts; /* collisionless particles only (the engine gives
                           gas its own gparts): x, v_full, mass, id set,
                           type GPART_DARK_MATTER; malloc'ed */
};

struct scene {
  const char *name;
  const char *description;
  int hydro; /* the scene needs hydrodynamics */
  /* "Section:key", "value" pairs, ended by NULL */
  const char *const *defaults;
  int (*build)(const struct params *p, struct scene_particles *out,
               struct sph_error *e);
  int gravity; /* the scene needs self-gravity */
};

/* The scene called name, or NULL (then e lists the valid names). */
const struct scene *scene_find(const char *name, struct sph_error *e);

/* The scene names separated by '|', for help texts. */
const char *scene_names(void);

/* Sets the scene's defaults in p's scene layer. */
int scene_set_defaults(const struct scene *sc, struct params *p,
                       struct sph_error *e);

#endif
