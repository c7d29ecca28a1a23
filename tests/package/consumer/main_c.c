/* Links the installed C interface from C99 and checks geometric-pd against its
 * closed form: at rest, a rotation of theta about z from the desired attitude
 * gives e_R = sin(theta) z, so tau = -kR sin(theta) z. */
#include <keepout/keepout.h>
#include <math.h>
#include <stdio.h>

int main(void) {
  const double theta = 0.7; /* [rad] */
  keepout_geometric_pd_config g = {0};
  keepout_law law;
  keepout_state x = {0};
  keepout_reference ref = {0};
  keepout_output out;
  char error[256] = "";
  int i;
  for (i = 0; i < 3; ++i) g.inertia_B[i][i] = ref.R_ND[i][i] = 1.0;
  g.kR = 4.0;
  g.kW = 8.0;
  x.R_NB[0][0] = cos(theta), x.R_NB[0][1] = -sin(theta);
  x.R_NB[1][0] = sin(theta), x.R_NB[1][1] = cos(theta);
  x.R_NB[2][2] = 1.0;
  if (keepout_law_init_geometric_pd(&law, &g, error, sizeof error) != KEEPOUT_OK) {
    fprintf(stderr, "init: %s\n", error);
    return 1;
  }
  if (keepout_law_update(&law, &x, &ref, 0.0, &out) != KEEPOUT_OK) return 1;
  printf("keepout %s: tau_z = %.15f (expected %.15f)\n", keepout_version(), out.tau_B[2], -g.kR * sin(theta));
  return fabs(out.tau_B[2] + g.kR * sin(theta)) < 1e-14 && out.tau_B[0] == 0.0 ? 0 : 1;
}
