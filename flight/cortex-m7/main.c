/*
 * The Cortex-M7 image's application (make flight): every entry point of the
 * C interface in float (keepout.h under KEEPOUT_REAL_FLOAT), as flight
 * software would call them: configs from the defaults, the three laws and
 * the safety filter initialised in static storage, then control steps. The
 * results go to a volatile sink so that nothing is optimised away; the image
 * is measured (sizes, stack depths) and checked for heap and exception
 * symbols, not run (docs/c_api.md, "Flight builds").
 */
#include <math.h>
#include <stddef.h>

#include "keepout/keepout.h"

static keepout_law laws[3];
static keepout_safety_filter filter;
static char error[128];

volatile float sink;
volatile int status_sink;
volatile const char* text_sink;

static void identity(float m[3][3]) {
  int i, j;
  for (i = 0; i < 3; ++i)
    for (j = 0; j < 3; ++j) m[i][j] = i == j ? 1.0f : 0.0f;
}

static void diagonal(float m[3][3], float a, float b, float c) {
  identity(m);
  m[0][0] = a, m[1][1] = b, m[2][2] = c;
}

/* The paper's Example 1: one 12-degree cone, boresight body x. */
static keepout_cone_set example_cones(void) {
  keepout_cone_set c = {0};
  c.sensor_count = 1;
  c.sensors_B[0][0] = 1.0f;
  c.count = 1;
  c.cones[0].axis_N[0] = 0.9276f;
  c.cones[0].axis_N[1] = 0.3736f;
  c.cones[0].half_angle_rad = 0.20943951f;
  return c;
}

static int init_all(const keepout_cone_set* cones) {
  keepout_ftsmc_config f;
  keepout_kulumani_lee_config k = {0};
  keepout_geometric_pd_config g = {0};
  keepout_safety_config s = {0};
  int bad = 0;
  keepout_ftsmc_config_default(&f);
  diagonal(f.inertia_B, 250.0f, 400.0f, 300.0f);
  diagonal(k.inertia_B, 250.0f, 400.0f, 300.0f);
  diagonal(g.inertia_B, 250.0f, 400.0f, 300.0f);
  diagonal(s.inertia_B, 250.0f, 400.0f, 300.0f);
  bad |= keepout_kulumani_lee_config_default(&k) != KEEPOUT_OK;
  bad |= keepout_geometric_pd_config_default(&g) != KEEPOUT_OK;
  bad |= keepout_law_init_ftsmc(&laws[0], &f, cones, error, sizeof error) != KEEPOUT_OK;
  bad |= keepout_law_init_kulumani_lee(&laws[1], &k, cones, error, sizeof error) != KEEPOUT_OK;
  bad |= keepout_law_init_geometric_pd(&laws[2], &g, error, sizeof error) != KEEPOUT_OK;
  s.max_torque_B[0] = s.max_torque_B[1] = s.max_torque_B[2] = 1.0f;
  s.disturbance_bound = 0.1f;
  s.alpha = 1.0f;
  s.control_period = 0.1f;
  bad |= keepout_safety_filter_init(&filter, &s, cones, error, sizeof error) != KEEPOUT_OK;
  f.p1 = 1.5f; /* a refused config writes its message */
  bad |= keepout_law_init_ftsmc(&laws[0], &f, cones, error, sizeof error) != KEEPOUT_INVALID_ARGUMENT;
  f.p1 = 0.6f;
  bad |= keepout_law_init_ftsmc(&laws[0], &f, cones, error, sizeof error) != KEEPOUT_OK;
  text_sink = error;
  return bad;
}

/* The cone where a moving sky would put it at t [s]: Example 1's axis
 * turning about inertial z at 1 mrad/s, as a Sun cone is fed each period. */
static keepout_cone_motion sky_cone(float t) {
  keepout_cone_motion m = {0};
  const float a = 1e-3f * t, c = cosf(a), s = sinf(a);
  m.axis_N[0] = c * 0.9276f - s * 0.3736f;
  m.axis_N[1] = s * 0.9276f + c * 0.3736f;
  m.axis_rate_N[2] = 1e-3f;
  m.half_angle_rad = 0.20943951f;
  return m;
}

static void step(float t, const keepout_state* x, const keepout_reference* ref) {
  keepout_output out;
  keepout_safety_step filtered;
  const keepout_cone_motion motion = sky_cone(t);
  float z[3], z_dot[3];
  int l;
  for (l = 0; l < 3; ++l) {
    status_sink = keepout_law_set_cones(&laws[l], &motion, 1, t, error, sizeof error);
    status_sink = keepout_law_update(&laws[l], x, ref, t, &out);
    status_sink = keepout_safety_filter_apply(&filter, x, out.tau_B, 0.0f, &filtered);
    sink = filtered.tau_B[0] + filtered.tau_B[1] + filtered.tau_B[2] + out.diag.psi;
  }
  status_sink = keepout_law_internal_state(&laws[1], z);
  status_sink = keepout_law_internal_state_rate(&laws[1], x, z, ref, t, z_dot);
  z[0] += 0.1f * z_dot[0], z[1] += 0.1f * z_dot[1], z[2] += 0.1f * z_dot[2];
  status_sink = keepout_law_set_internal_state(&laws[1], z);
}

int main(void) {
  const keepout_cone_set cones = example_cones();
  keepout_state x = {0};
  keepout_reference ref = {0};
  float lambda = 0.0f;
  int k;
  text_sink = keepout_version();
  if (init_all(&cones)) return 1;
  identity(ref.R_ND);
  /* A slow turn about body z from the identity: R_NB = exp(theta z^). */
  for (k = 0; k < 100; ++k) {
    const float theta = 0.01f * (float)k, c = cosf(theta), s = sinf(theta);
    identity(x.R_NB);
    x.R_NB[0][0] = c, x.R_NB[0][1] = -s, x.R_NB[1][0] = s, x.R_NB[1][1] = c;
    x.omega_BN_B[2] = 0.01f;
    step(0.1f * (float)k, &x, &ref);
  }
  status_sink = keepout_ftsmc_smallest_lambda(&laws[0], &x, &ref, &lambda);
  sink = lambda;
  for (k = 0; k < 3; ++k) status_sink = keepout_law_reset(&laws[k]);
  text_sink = keepout_status_string(status_sink);
  return 0;
}
