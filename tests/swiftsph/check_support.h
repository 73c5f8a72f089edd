/* check_support.h - what the gravity unit tests share: counted checks that
 * print the measured value beside its bound (so each run shows its
 * margin, not only pass or fail), and reproducible uniform numbers.
 * Header-only: each test is its own program and includes it once. */
#ifndef SWIFTSPH_TESTS_CHECK_SUPPORT_H
#define SWIFTSPH_TESTS_CHECK_SUPPORT_H

#include <stdio.h>
#include <stdlib.h>

/* Failed checks so far; main returns check_status(). */
static int check_failures;

/* Counts a failure unless value <= bound (a NaN fails); prints both. */
static inline void check_below(const char *what, double value, double bound) {
  const int ok = value <= bound;
  printf("%-58s %.3e  (bound %.3e) %s\n", what, value, bound, ok ? "ok" : "FAIL");
  if (!ok) check_failures++;
}

/* Counts a failure unless ok. */
static inline void check_true(int ok, const char *what) {
  if (ok) return;
  printf("FAIL %s\n", what);
  check_failures++;
}

/* 0 when no check failed, 1 otherwise. */
static inline int check_status(void) { return check_failures ? 1 : 0; }

/* Uniform in [lo, hi) from rand(), strictly inside (the test seeds it). */
static inline double check_uniform(double lo, double hi) {
  return lo + (hi - lo) * ((double)rand() + 0.5) / ((double)RAND_MAX + 1.0);
}

#endif
