/*
 * The C interface (include/keepout/keepout.h), from C99 (-std=c99 -Wall
 * -Wextra -Werror -pedantic), in the scalar it is compiled for: double, or
 * float with -DKEEPOUT_REAL_FLOAT. `make test` builds both against the
 * library built with -fno-exceptions -fno-rtti, and `make flight` runs both
 * on aarch64 under qemu against the files the x86 build wrote.
 *
 * 1. Every case that keepout_capi_reference wrote (the four demo runs,
 *    ftsmc-tracking, kulumani-lee, geometric-pd and the safety filter): the
 *    C law, given the C++ law's inputs of the first 1000 control steps,
 *    returns the C++ torque, in this scalar, to REL_TOL relative (|tau_C -
 *    tau_C++|_inf <= REL_TOL |tau_C++|_inf at every step) with the same
 *    status, and the C filter the C++ filter's torque, h_min (relative to
 *    max(|h_min|, 1 rad)) and flags. All
 *    the cases' instances are initialised first and stepped in lockstep, so
 *    any state shared between instances would show as a difference.
 * 2. The interface's contract: version, status names, NULL pointers,
 *    uninitialised storage, every kind of config error with its message,
 *    non-finite inputs, the wrong law.
 *
 * Usage: keepout_capi_test REFERENCE_DIR   (the directory of index.txt)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "keepout/keepout.h"

/* The tolerance of the reproduction, relative (make flight's: the same
 * library on another processor, docs/c_api.md). On x86 the C and C++
 * results are equal; the tolerance is for another libm and compiler. */
#ifdef KEEPOUT_REAL_FLOAT
#define REL_TOL 1e-5
#define SCALAR "float"
#else
#define REL_TOL 1e-12
#define SCALAR "double"
#endif
#define MAX_CASES 16

static int failures = 0;

static void check(int ok, const char* what) {
  printf("%s %s\n", ok ? "ok    " : "FAILED", what);
  if (!ok) ++failures;
}

/* ---- reading the reference files ----------------------------------------- */

static FILE* in = NULL;
static const char* in_path = "";

static void bad_file(const char* what) {
  fprintf(stderr, "%s: %s\n", in_path, what);
  exit(1);
}

static void expect(const char* key) {
  char token[64];
  if (fscanf(in, "%63s", token) != 1 || strcmp(token, key) != 0) {
    fprintf(stderr, "%s: expected '%s'\n", in_path, key);
    exit(1);
  }
}

static double num(void) {
  double v;
  if (fscanf(in, "%lf", &v) != 1) bad_file("expected a number");
  return v;
}

static int integer(void) {
  int v;
  if (fscanf(in, "%d", &v) != 1) bad_file("expected an integer");
  return v;
}

static void word(char* out, size_t size) {
  char format[16];
  sprintf(format, "%%%us", (unsigned)(size - 1));
  if (fscanf(in, format, out) != 1) bad_file("expected a word");
}

/* A number of the file in this scalar: a float rounds the double read. */
static keepout_real real(void) { return (keepout_real)num(); }

static void vec(keepout_real v[3]) {
  int i;
  for (i = 0; i < 3; ++i) v[i] = real();
}

static void mat(keepout_real m[3][3]) {
  int i, j;
  for (i = 0; i < 3; ++i)
    for (j = 0; j < 3; ++j) m[i][j] = real();
}

static keepout_real field(const char* key) {
  expect(key);
  return real();
}

/* ---- one case --------------------------------------------------------------- */

/* One scalar's outputs of a step, as the C++ side wrote them. */
typedef struct step_outputs {
  keepout_real z_dot[3];
  keepout_real tau[3];
  int status;
  keepout_safety_step filtered;
} step_outputs;

typedef struct step_record {
  keepout_real t;
  keepout_state x;
  keepout_reference ref;
  keepout_real z[3];
  step_outputs want; /* in this scalar; the other scalar's are read and dropped */
} step_record;

typedef struct case_data {
  char name[64];
  char law_name[32];
  keepout_law law;
  int has_filter;
  keepout_safety_filter filter;
  int has_lambda;
  double epsilon; /* ftsmc's epsilon [-], the scale of the smallest lambda's rounding */
  keepout_real lambda_smallest; /* [1/s] */
  int steps;
  step_record* rec;
  double tau_err, filter_err; /* largest relative difference to C++ [-] */
  int status_mismatch, flag_mismatch, api_errors, filter_active;
} case_data;

static void read_cones(keepout_cone_set* cones) {
  int i;
  expect("sensors");
  cones->sensor_count = integer();
  if (cones->sensor_count < 1 || cones->sensor_count > KEEPOUT_MAX_SENSORS) bad_file("sensor count");
  for (i = 0; i < cones->sensor_count; ++i) {
    expect("sensor");
    vec(cones->sensors_B[i]);
  }
  expect("cones");
  cones->count = integer();
  if (cones->count < 0 || cones->count > KEEPOUT_MAX_CONES) bad_file("too many cones");
  for (i = 0; i < cones->count; ++i) {
    expect("cone");
    vec(cones->cones[i].axis_N);
    cones->cones[i].half_angle_rad = real();
    cones->cones[i].kind = integer();
    cones->cones[i].sensor = integer();
    vec(cones->cones[i].axis_rate_N);
  }
}

static void init_law(case_data* c) {
  char error[256] = "";
  keepout_status s = KEEPOUT_INVALID_ARGUMENT;
  keepout_cone_set cones = {0};
  expect("law");
  word(c->law_name, sizeof c->law_name);
  if (strncmp(c->law_name, "ftsmc", 5) == 0) {
    keepout_ftsmc_config f;
    f.variant = strcmp(c->law_name, "ftsmc") == 0                 ? KEEPOUT_FTSMC
                : strcmp(c->law_name, "ftsmc-unconstrained") == 0 ? KEEPOUT_FTSMC_UNCONSTRAINED
                                                                    : KEEPOUT_FTSMC_TRACKING;
    expect("inertia_B");
    mat(f.inertia_B);
    f.alpha = field("alpha");
    f.beta1 = field("beta1");
    f.beta2 = field("beta2");
    f.p = field("p");
    f.q = field("q");
    f.epsilon = field("epsilon");
    c->epsilon = (double)f.epsilon;
    f.beta3 = field("beta3");
    f.beta4 = field("beta4");
    f.p1 = field("p1");
    f.q1 = field("q1");
    f.lambda = field("lambda");
    f.psi_max = field("psi_max");
    f.boundary_layer = field("boundary_layer");
    f.tau_bar_d = field("tau_bar_d");
    f.tracking_epsilon = field("tracking_epsilon");
    read_cones(&cones);
    s = keepout_law_init_ftsmc(&c->law, &f, &cones, error, sizeof error);
  } else if (strcmp(c->law_name, "kulumani-lee") == 0) {
    keepout_kulumani_lee_config k;
    expect("inertia_B");
    mat(k.inertia_B);
    expect("G");
    vec(k.G);
    k.kp = field("kp");
    k.kv = field("kv");
    k.alpha = field("alpha");
    k.kd = field("kd");
    k.c = field("c");
    expect("adaptive");
    k.adaptive = integer();
    read_cones(&cones);
    s = keepout_law_init_kulumani_lee(&c->law, &k, &cones, error, sizeof error);
  } else if (strcmp(c->law_name, "geometric-pd") == 0) {
    keepout_geometric_pd_config g;
    expect("inertia_B");
    mat(g.inertia_B);
    g.kR = field("kR");
    g.kW = field("kW");
    read_cones(&cones); /* written for every law; geometric-pd ignores the cones */
    s = keepout_law_init_geometric_pd(&c->law, &g, error, sizeof error);
  } else {
    bad_file("unknown law");
  }
  if (s != KEEPOUT_OK) {
    fprintf(stderr, "%s: init failed: %s: %s\n", c->name, keepout_status_string(s), error);
    exit(1);
  }

  expect("safety");
  c->has_filter = integer();
  if (c->has_filter) {
    keepout_safety_config sc;
    expect("inertia_B");
    mat(sc.inertia_B);
    expect("max_torque_B");
    vec(sc.max_torque_B);
    sc.disturbance_bound = field("disturbance_bound");
    expect("stored_momentum");
    sc.stored_momentum = integer();
    sc.buffer_rad = field("buffer_rad");
    sc.alpha = field("alpha");
    sc.control_period = field("control_period");
    s = keepout_safety_filter_init(&c->filter, &sc, &cones, error, sizeof error);
    if (s != KEEPOUT_OK) {
      fprintf(stderr, "%s: filter init failed: %s: %s\n", c->name, keepout_status_string(s), error);
      exit(1);
    }
  }
}

static void read_outputs(step_outputs* o, int has_filter) {
  vec(o->z_dot);
  vec(o->tau);
  o->status = integer();
  if (has_filter) {
    vec(o->filtered.tau_B);
    o->filtered.h_min = real();
    o->filtered.cone = integer();
    o->filtered.active = integer();
    o->filtered.infeasible = integer();
    o->filtered.clipped = integer();
  }
}

static void read_case(const char* dir, const char* name, case_data* c) {
  char path[1024];
  int k;
  static const case_data empty = {0};
  *c = empty;
  if (snprintf(path, sizeof path, "%s/%s.txt", dir, name) >= (int)sizeof path) bad_file("path too long");
  in_path = path;
  in = fopen(path, "r");
  if (!in) bad_file("cannot open");
  expect("case");
  word(c->name, sizeof c->name);
  init_law(c);
  {
    char token[64];
    if (fscanf(in, "%63s", token) != 1) bad_file("truncated");
    if (strcmp(token, "lambda_smallest") == 0) {
      const double d = num();
      expect("lambda_smallest_f32");
      c->has_lambda = 1;
      /* cppcheck-suppress duplicateExpression ; keepout_real is float or double by the build */
      c->lambda_smallest = sizeof(keepout_real) == sizeof(float) ? (keepout_real)num() : (keepout_real)d;
      /* cppcheck-suppress duplicateExpression ; as above */
      if (sizeof(keepout_real) != sizeof(float)) (void)num();
      expect("steps");
    } else if (strcmp(token, "steps") != 0) {
      bad_file("expected 'steps'");
    }
  }
  c->steps = integer();
  c->rec = calloc((size_t)c->steps, sizeof *c->rec);
  if (!c->rec) bad_file("out of memory");
  for (k = 0; k < c->steps; ++k) {
    step_record* r = &c->rec[k];
    expect("step");
    r->t = num();
    mat(r->x.R_NB);
    vec(r->x.omega_BN_B);
    mat(r->ref.R_ND);
    vec(r->ref.omega_DN_D);
    vec(r->ref.omega_dot_DN_D);
    vec(r->z);
    {
      step_outputs in_double, in_float;
      read_outputs(&in_double, c->has_filter);
      read_outputs(&in_float, c->has_filter);
      /* cppcheck-suppress duplicateExpression ; keepout_real is float or double by the build: the line serves both */
      r->want = sizeof(keepout_real) == sizeof(float) ? in_float : in_double;
    }
  }
  fclose(in);
  in = NULL;
}

/* |a - b|_inf / |b|_inf, 0 when both are zero; a NaN difference gives NaN, which fails every check. */
static double rel_diff(const keepout_real a[3], const keepout_real b[3]) {
  double d = 0.0, n = 0.0;
  int i;
  for (i = 0; i < 3; ++i) {
    const double e = fabs((double)a[i] - (double)b[i]);
    if (!(e <= d)) d = e;
    if (fabs((double)b[i]) > n) n = fabs((double)b[i]);
  }
  return d == 0.0 ? 0.0 : d / n;
}

/* h_min [rad] is a difference of angles of order 1 rad, so its rounding is
 * absolute near its zero crossing: relative to max(|h_min|, 1 rad). */
static double angle_diff(keepout_real a, keepout_real b) {
  const double e = fabs((double)a - (double)b), n = fabs((double)b);
  return e == 0.0 ? 0.0 : e / (n > 1.0 ? n : 1.0);
}

static void worst(double* m, double e) {
  if (!(e <= *m)) *m = e;
}

static void step_case(case_data* c, int k) {
  const step_record* r = &c->rec[k];
  const step_outputs* want = &r->want;
  keepout_output out;
  keepout_status s;
  if (strcmp(c->law_name, "kulumani-lee") == 0) {
    keepout_real z_dot[3];
    if (keepout_law_set_internal_state(&c->law, r->z) != KEEPOUT_OK) ++c->api_errors;
    if (keepout_law_internal_state_rate(&c->law, &r->x, r->z, &r->ref, r->t, z_dot) != KEEPOUT_OK) ++c->api_errors;
    worst(&c->tau_err, rel_diff(z_dot, want->z_dot));
  }
  s = keepout_law_update(&c->law, &r->x, &r->ref, r->t, &out);
  if ((int)s != want->status || out.diag.status != want->status) ++c->status_mismatch;
  worst(&c->tau_err, rel_diff(out.tau_B, want->tau));
  if (c->has_filter) {
    keepout_safety_step f;
    /* The C++ filter filtered the C++ torque: give the C filter that one. */
    if (keepout_safety_filter_apply(&c->filter, &r->x, want->tau, 0, &f) != KEEPOUT_OK) ++c->api_errors;
    worst(&c->filter_err, rel_diff(f.tau_B, want->filtered.tau_B));
    worst(&c->filter_err, angle_diff(f.h_min, want->filtered.h_min));
    if (f.cone != want->filtered.cone || f.active != want->filtered.active ||
        f.infeasible != want->filtered.infeasible || f.clipped != want->filtered.clipped)
      ++c->flag_mismatch;
    c->filter_active += f.active;
  }
}

/* The smallest lambda is the difference (|S| - rho_free) sqrt(|e_r|^2 + eps^2) / h,
 * so its rounding scales with the larger of the two terms: it is compared
 * relative to max(lambda, |S| sqrt(|e_r|^2 + eps^2) / h) at the first step. */
static double lambda_scale(case_data* c) {
  keepout_output out;
  double s2 = 0.0, r2 = 0.0, scale;
  int i;
  (void)keepout_law_update(&c->law, &c->rec[0].x, &c->rec[0].ref, c->rec[0].t, &out);
  for (i = 0; i < 3; ++i) s2 += (double)out.diag.S[i] * out.diag.S[i], r2 += (double)out.diag.e_r[i] * out.diag.e_r[i];
  scale = sqrt(s2) * sqrt(r2 + c->epsilon * c->epsilon) / (double)out.diag.h;
  return fabs((double)c->lambda_smallest) > scale ? fabs((double)c->lambda_smallest) : scale;
}

static void reproduce(const char* dir) {
  static case_data cases[MAX_CASES];
  char path[1024], name[64], what[256];
  int n, i, k;
  if (snprintf(path, sizeof path, "%s/index.txt", dir) >= (int)sizeof path) bad_file("path too long");
  in_path = path;
  in = fopen(path, "r");
  if (!in) bad_file("cannot open (run keepout_capi_reference first)");
  expect("cases");
  n = integer();
  if (n < 1 || n > MAX_CASES) bad_file("bad case count");
  {
    char names[MAX_CASES][64];
    for (i = 0; i < n; ++i) word(names[i], sizeof names[i]);
    fclose(in);
    in = NULL;
    for (i = 0; i < n; ++i) read_case(dir, names[i], &cases[i]);
  }

  /* Lockstep: every instance is live while the others step. */
  for (k = 0; k < 1000; ++k)
    for (i = 0; i < n; ++i)
      if (k < cases[i].steps) step_case(&cases[i], k);

  for (i = 0; i < n; ++i) {
    case_data* c = &cases[i];
    strcpy(name, c->name);
    snprintf(what, sizeof what,
             "%s, %s (%s, %d steps): torque within %g relative of C++ (largest difference %.3g), status equal",
             SCALAR, name, c->law_name, c->steps, REL_TOL, c->tau_err);
    check(c->steps >= 1000 && c->tau_err <= REL_TOL && c->status_mismatch == 0 && c->api_errors == 0, what);
    if (c->has_filter) {
      snprintf(what, sizeof what,
               "%s, %s: filtered torque and h_min within %g relative of C++ (largest %.3g), flags equal; active at %d steps",
               SCALAR, name, REL_TOL, c->filter_err, c->filter_active);
      check(c->filter_err <= REL_TOL && c->flag_mismatch == 0 && c->filter_active > 0, what);
    }
    if (c->has_lambda) {
      keepout_real lambda = -1;
      const keepout_status s = keepout_ftsmc_smallest_lambda(&c->law, &c->rec[0].x, &c->rec[0].ref, &lambda);
      const double d = fabs((double)lambda - (double)c->lambda_smallest), e = d == 0.0 ? 0.0 : d / lambda_scale(c);
      snprintf(what, sizeof what, "%s, %s: smallest lambda %.17g 1/s within %g relative of C++ %.17g (%.3g)", SCALAR, name,
               (double)lambda, REL_TOL, (double)c->lambda_smallest, e);
      check(s == KEEPOUT_OK && e <= REL_TOL, what);
    }
    free(c->rec);
  }
}

/* ---- the contract ------------------------------------------------------------- */

static void identity(keepout_real m[3][3]) {
  int i, j;
  for (i = 0; i < 3; ++i)
    for (j = 0; j < 3; ++j) m[i][j] = i == j ? 1.0 : 0.0;
}

static keepout_cone_set one_cone(void) {
  keepout_cone_set c = {0};
  c.sensor_count = 1;
  c.sensors_B[0][0] = 1.0;
  c.count = 1;
  c.cones[0].axis_N[1] = 1.0;
  c.cones[0].half_angle_rad = 0.3;
  return c;
}

static int contains(const char* text, const char* part) { return strstr(text, part) != NULL; }

/* The scalar's smallest subnormal and its exact text; a component whose
 * square overflows the norm (double), or an infinite one (a float's square
 * does not overflow: the init checks in double). */
#ifdef KEEPOUT_REAL_FLOAT
#define TINY 1.40129846e-45f
#define TINY_TEXT "1.4012984643248171e-45"
#define HUGE_COMPONENT INFINITY
#else
#define TINY 5e-324
#define TINY_TEXT "4.9406564584124654e-324"
#define HUGE_COMPONENT 1e300
#endif

static void contract(void) {
  keepout_law law;
  keepout_ftsmc_config f;
  keepout_cone_set cones = one_cone();
  keepout_state x = {0};
  keepout_reference ref = {0};
  keepout_output out;
  char error[256];
  keepout_status s;

  check(strcmp(keepout_version(), KEEPOUT_EXPECTED_VERSION) == 0, "keepout_version() is the project's version");
  check(strcmp(keepout_status_string(KEEPOUT_INSIDE_CONE), "inside_cone") == 0 &&
            strcmp(keepout_status_string(KEEPOUT_NOT_INITIALISED), "not_initialised") == 0 &&
            strcmp(keepout_status_string(99), "unknown") == 0 && strcmp(keepout_status_string(-1), "unknown") == 0,
        "status names");

  identity(x.R_NB);
  identity(ref.R_ND);
  /* cppcheck-suppress memsetClassFloat ; zeroed storage is the case under test */
  memset(&law, 0, sizeof law);
  check(keepout_law_update(&law, &x, &ref, 0.0, &out) == KEEPOUT_NOT_INITIALISED &&
            keepout_law_reset(&law) == KEEPOUT_NOT_INITIALISED,
        "zeroed storage is not an initialised law");

  keepout_ftsmc_config_default(&f);
  check(keepout_law_init_ftsmc(NULL, &f, &cones, NULL, 0) == KEEPOUT_NULL_POINTER &&
            keepout_law_init_ftsmc(&law, NULL, &cones, NULL, 0) == KEEPOUT_NULL_POINTER &&
            keepout_law_init_ftsmc(&law, &f, NULL, NULL, 0) == KEEPOUT_NULL_POINTER,
        "init refuses NULL pointers");
  s = keepout_law_init_ftsmc(&law, &f, &cones, error, sizeof error);
  check(s == KEEPOUT_OK, "the default ftsmc config initialises");
  check(keepout_law_update(&law, NULL, &ref, 0.0, &out) == KEEPOUT_NULL_POINTER &&
            keepout_law_update(&law, &x, &ref, 0.0, NULL) == KEEPOUT_NULL_POINTER,
        "update refuses NULL pointers");

  /* At the desired attitude, moving, the boresight (body x) 90 deg from the cone (inertial y): in the domain. */
  x.omega_BN_B[2] = 0.01;
  s = keepout_law_update(&law, &x, &ref, 0.0, &out);
  check(s == KEEPOUT_OK && out.diag.status == KEEPOUT_OK && isfinite(out.tau_B[2]) && out.tau_B[2] < 0.0,
        "a state in the domain: ok, a finite torque that opposes the rate");
  {
    keepout_state bad = x;
    bad.omega_BN_B[1] = NAN;
    s = keepout_law_update(&law, &bad, &ref, 0.0, &out);
    check(s == KEEPOUT_NON_FINITE && out.tau_B[0] == 0.0 && out.tau_B[1] == 0.0 && out.tau_B[2] == 0.0,
          "a NaN rate: non_finite and zero torque, no NaN");
    s = keepout_law_update(&law, &x, &ref, INFINITY, &out);
    check(s == KEEPOUT_NON_FINITE, "an infinite time: non_finite");
  }
  {
    keepout_state inside = {0};
    identity(inside.R_NB);
    inside.R_NB[0][0] = 0.0, inside.R_NB[0][1] = -1.0, inside.R_NB[1][0] = 1.0, inside.R_NB[1][1] = 0.0;
    /* 90 deg about z maps body x to inertial y, the cone's axis. */
    s = keepout_law_update(&law, &inside, &ref, 0.0, &out);
    check(s == KEEPOUT_INSIDE_CONE && out.diag.cone == 0 && out.tau_B[0] == 0.0,
          "the boresight on a cone's axis: inside_cone, the cone named, zero torque");
  }

  /* The sky's cones (keepout_law_set_cones): the cone grown to 0.5 rad about inertial x, the body's x,
     with rates: the boresight now inside it; refusals leave the law unchanged. */
  {
    keepout_cone_motion m = {{1.0, 0.0, 0.0}, {0.0, 0.0, 0.01}, {0.0, 0.0, 0.25}, 0.5, 0.01, 0.0};
    keepout_output before, after;
    check(keepout_law_set_cones(NULL, &m, 1, 0.0, NULL, 0) == KEEPOUT_NULL_POINTER &&
              keepout_law_set_cones(&law, NULL, 1, 0.0, NULL, 0) == KEEPOUT_NULL_POINTER,
          "set_cones refuses NULL pointers");
    keepout_law_update(&law, &x, &ref, 0.0, &before);
    s = keepout_law_set_cones(&law, &m, 2, 0.0, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "keepout_cone_motion.count = 2: must be the law's constraint count"),
          error);
    m.half_angle_rad = 4.0;
    s = keepout_law_set_cones(&law, &m, 1, 0.0, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "keepout_cone_motion.motions[0].half_angle_rad = 4: must be in"),
          error);
    m.half_angle_rad = 0.5;
    m.axis_rate_dot_N[1] = NAN;
    s = keepout_law_set_cones(&law, &m, 1, 0.0, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "keepout_cone_motion.motions[0].axis_rate_dot_N = [0, nan, 0.25]"),
          error);
    m.axis_rate_dot_N[1] = 0.0;
    s = keepout_law_set_cones(&law, &m, 1, NAN, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "keepout_cone_motion.t = nan: must be finite"), error);
    keepout_law_update(&law, &x, &ref, 0.0, &after);
    check(memcmp(before.tau_B, after.tau_B, sizeof before.tau_B) == 0, "a refused set leaves the law unchanged");
    check(keepout_law_set_cones(&law, &m, 1, 2.0, error, sizeof error) == KEEPOUT_OK, "the sky's cone is taken");
    s = keepout_law_update(&law, &x, &ref, 2.0, &out);
    check(s == KEEPOUT_INSIDE_CONE && out.diag.cone == 0, "the law sees the cone where the sky put it");
    m.axis_N[0] = 0.0, m.axis_N[1] = 1.0, m.half_angle_rad = 0.3;
    m.axis_rate_N[2] = 0.0, m.axis_rate_dot_N[2] = 0.0, m.half_angle_rate = 0.0;
    check(keepout_law_set_cones(&law, &m, 1, 0.0, error, sizeof error) == KEEPOUT_OK, "and the cone put back");
    keepout_law_update(&law, &x, &ref, 0.0, &after);
    check(memcmp(before.tau_B, after.tau_B, sizeof before.tau_B) == 0, "the cone put back: the torque as built");
  }

  {
    keepout_real z[3] = {0, 0, 0};
    check(keepout_law_internal_state(&law, z) == KEEPOUT_WRONG_LAW &&
              keepout_law_set_internal_state(&law, z) == KEEPOUT_WRONG_LAW,
          "ftsmc has no internal state: wrong_law");
  }

  /* Config errors: the field, its value and what is allowed, on one line; the law is left uninitialised. */
  {
    keepout_ftsmc_config g = f;
    g.p1 = 1.5;
    s = keepout_law_init_ftsmc(&law, &g, &cones, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "keepout_ftsmc_config.p1 = 1.5: must be in (0, 1)") &&
              !contains(error, "\n"),
          error);
    check(keepout_law_update(&law, &x, &ref, 0.0, &out) == KEEPOUT_NOT_INITIALISED,
          "a failed init leaves the law uninitialised");
    g = f;
    g.lambda = NAN;
    s = keepout_law_init_ftsmc(&law, &g, &cones, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "keepout_ftsmc_config.lambda = nan"), error);
    g = f;
    g.variant = 7;
    s = keepout_law_init_ftsmc(&law, &g, &cones, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "variant = 7"), error);
    g = f;
    g.inertia_B[0][1] = 0.5; /* not symmetric */
    s = keepout_law_init_ftsmc(&law, &g, &cones, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "inertia_B: must be symmetric"), error);
    g = f;
    g.inertia_B[2][2] = -1.0;
    s = keepout_law_init_ftsmc(&law, &g, &cones, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "inertia_B: must be positive-definite"), error);
  }
  {
    keepout_cone_set c = cones;
    c.count = 17;
    s = keepout_law_init_ftsmc(&law, &f, &c, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "keepout_cone_set.count = 17"), error);
    c = cones;
    c.cones[0].half_angle_rad = TINY; /* the smallest subnormal of the scalar, printed exactly */
    s = keepout_law_init_ftsmc(&law, &f, &c, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "cones[0].half_angle_rad = " TINY_TEXT), error);
    c = cones;
    c.cones[0].axis_N[0] = HUGE_COMPONENT, c.cones[0].axis_N[1] = HUGE_COMPONENT;
    s = keepout_law_init_ftsmc(&law, &f, &c, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "cones[0].axis_N"), error);
    c = cones;
    c.sensors_B[0][0] = 0.0;
    s = keepout_law_init_ftsmc(&law, &f, &c, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "keepout_cone_set.sensors_B[0] = [0, 0, 0]"), error);
    c = cones;
    c.sensor_count = 0;
    s = keepout_law_init_ftsmc(&law, &f, &c, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT &&
              contains(error, "keepout_cone_set.sensor_count = 0: must be in 1 .. KEEPOUT_MAX_SENSORS (8)"),
          error);
    c = cones;
    c.cones[0].sensor = 1;
    s = keepout_law_init_ftsmc(&law, &f, &c, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT &&
              contains(error, "keepout_cone_set.cones[0].sensor = 1: must be a sensor index, 0 .. sensor_count - 1"),
          error);
    c = cones;
    c.cones[0].kind = 2;
    s = keepout_law_init_ftsmc(&law, &f, &c, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT &&
              contains(error, "keepout_cone_set.cones[0].kind = 2: must be KEEPOUT_KEEP_OUT (0) or KEEPOUT_KEEP_IN (1)"),
          error);
    c = cones;
    c.cones[0].axis_rate_N[2] = INFINITY;
    s = keepout_law_init_ftsmc(&law, &f, &c, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "keepout_cone_set.cones[0].axis_rate_N = [0, 0, inf]"), error);
    /* A keep-in zone around inertial y: the boresight (body x, inertial x at the identity) is 90 deg from its
       axis, outside a 30 deg zone: inside_cone, zero torque. */
    c = cones;
    c.cones[0].kind = KEEPOUT_KEEP_IN;
    c.cones[0].half_angle_rad = 0.5;
    check(keepout_law_init_ftsmc(&law, &f, &c, error, sizeof error) == KEEPOUT_OK, "a keep-in zone initialises");
    s = keepout_law_update(&law, &x, &ref, 0.0, &out);
    check(s == KEEPOUT_INSIDE_CONE && out.diag.cone == 0 && out.tau_B[2] == 0.0,
          "outside a keep-in zone: inside_cone, the zone named, zero torque");
    /* A short buffer still gets a terminated, truncated message. */
    c.count = 17;
    memset(error, 'x', sizeof error);
    s = keepout_law_init_ftsmc(&law, &f, &c, error, 8);
    check(s == KEEPOUT_INVALID_ARGUMENT && error[7] == '\0' && strlen(error) == 7, "an 8-byte error buffer: 7 characters and a NUL");
  }
  {
    keepout_kulumani_lee_config k;
    identity(k.inertia_B);
    check(keepout_kulumani_lee_config_default(&k) == KEEPOUT_OK, "kulumani-lee defaults for an inertia");
    k.adaptive = 2;
    s = keepout_law_init_kulumani_lee(&law, &k, &cones, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "keepout_kulumani_lee_config.adaptive = 2: must be 0 or 1"), error);
    k.adaptive = 1;
    k.G[1] = 0.0;
    s = keepout_law_init_kulumani_lee(&law, &k, &cones, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "keepout_kulumani_lee_config.G"), error);
    k.inertia_B[1][1] = 0.0;
    check(keepout_kulumani_lee_config_default(&k) == KEEPOUT_INVALID_ARGUMENT,
          "no defaults for a singular inertia");
  }
  {
    keepout_geometric_pd_config g;
    identity(g.inertia_B);
    check(keepout_geometric_pd_config_default(&g) == KEEPOUT_OK, "geometric-pd defaults for an inertia");
    g.kW = -1.0;
    s = keepout_law_init_geometric_pd(&law, &g, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "keepout_geometric_pd_config.kW = -1: must be finite and > 0"),
          error);
  }
  {
    keepout_safety_filter filter;
    keepout_safety_config c = {0};
    keepout_safety_step step;
    keepout_real tau[3] = {0.1f, 0, 0};
    identity(c.inertia_B);
    c.max_torque_B[0] = c.max_torque_B[1] = c.max_torque_B[2] = 1.0;
    c.disturbance_bound = 0.1;
    c.alpha = 1.0;
    c.control_period = 0.1;
    /* cppcheck-suppress memsetClassFloat ; zeroed storage is the case under test */
    memset(&filter, 0, sizeof filter);
    check(keepout_safety_filter_apply(&filter, &x, tau, 0.0, &step) == KEEPOUT_NOT_INITIALISED,
          "zeroed storage is not an initialised filter");
    check(keepout_safety_filter_init(&filter, &c, &cones, error, sizeof error) == KEEPOUT_OK, "a filter initialises");
    c.alpha = 11.0;
    s = keepout_safety_filter_init(&filter, &c, &cones, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "keepout_safety_config.alpha = 11: must be in (0, 1/control_period]"),
          error);
    c.alpha = 1.0;
    c.disturbance_bound = 1.0;
    s = keepout_safety_filter_init(&filter, &c, &cones, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "disturbance_bound = 1"), error);
    c.disturbance_bound = 0.1;
    c.max_torque_B[2] = INFINITY;
    s = keepout_safety_filter_init(&filter, &c, &cones, error, sizeof error);
    check(s == KEEPOUT_INVALID_ARGUMENT && contains(error, "max_torque_B"), error);
    c.max_torque_B[2] = 1.0;
    {
      keepout_cone_set turning = cones;
      turning.cones[0].axis_rate_N[1] = 0.25;
      s = keepout_safety_filter_init(&filter, &c, &turning, error, sizeof error);
      check(s == KEEPOUT_INVALID_ARGUMENT &&
                contains(error, "keepout_cone_set.cones[0].axis_rate_N = [0, 0.25, 0]: must be zero for the safety filter"),
            error);
    }
    check(keepout_safety_filter_init(&filter, &c, &cones, error, sizeof error) == KEEPOUT_OK, "the filter again");
    identity(x.R_NB);
    tau[1] = NAN;
    s = keepout_safety_filter_apply(&filter, &x, tau, 0.0, &step);
    check(s == KEEPOUT_NON_FINITE && step.tau_B[0] == 0.0 && step.tau_B[1] == 0.0, "a NaN torque: non_finite, zero torque");
    tau[1] = 0.0;
    check(keepout_safety_filter_apply(&filter, &x, tau, -1.0, &step) == KEEPOUT_INVALID_ARGUMENT, "a negative h_w");
    s = keepout_safety_filter_apply(&filter, &x, tau, 0.0, &step);
    check(s == KEEPOUT_OK && step.tau_B[0] == tau[0] && step.active == 0 && step.clipped == 0,
          "a small torque at rest, far from the cone, passes bit for bit");
  }
}

int main(int argc, char** argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: keepout_capi_test REFERENCE_DIR\n");
    return 2;
  }
  contract();
  reproduce(argv[1]);
  if (failures) fprintf(stderr, "%d check(s) failed\n", failures);
  return failures ? 1 : 0;
}
