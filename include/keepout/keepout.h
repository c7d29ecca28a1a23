/*
 * keepout's C interface (C99): the control laws and the safety filter, for
 * flight software (docs/c_api.md).
 *
 *  - No allocation and no global state. The caller owns every instance: a
 *    keepout_law or keepout_safety_filter is plain storage, filled by an init
 *    function and used by the others. Two instances never share anything.
 *    An instance holds no resource, so it needs no deinit: drop or reuse it.
 *  - No exception crosses this interface. Every function returns a
 *    keepout_status; init functions check every field of their config and
 *    say which one is wrong.
 *  - Fixed-width types, plain structs. Matrices are keepout_real[3][3]
 *    indexed [row][column]. Frames and units follow the C++ library's names:
 *    R_NB maps body vectors to inertial ones (v_N = R_NB v_B), omega_BN_B is
 *    the body's rate relative to the inertial frame, in body axes.
 *  - One scalar per translation unit: keepout_real is double, or float when
 *    KEEPOUT_REAL_FLOAT is defined before this header (a single-precision
 *    flight build, docs/c_api.md "Double and float").
 *
 * The functions run the C++ library's laws (include/keepout/control/), so a
 * torque here is the C++ torque bit for bit, in double and in float
 * (tests/capi/).
 */
#ifndef KEEPOUT_KEEPOUT_H
#define KEEPOUT_KEEPOUT_H

#include <stddef.h>
#include <stdint.h>

/* Every entry point is noexcept on the C++ side; C has no such keyword. */
#ifdef __cplusplus
#define KEEPOUT_NOEXCEPT noexcept
#else
#define KEEPOUT_NOEXCEPT
#endif

/* ---- the scalar ----------------------------------------------------------------
 * keepout_real is the scalar of every input and output. The library holds
 * both: under KEEPOUT_REAL_FLOAT each type and function that carries a
 * keepout_real is renamed to its _f32 spelling (keepout_law_update becomes
 * keepout_law_update_f32, keepout_state keepout_state_f32), so that a program
 * compiled for one scalar cannot link against the other's functions, and a
 * program may use both, one per source file. The code is written once, with
 * the names below. */
#ifdef KEEPOUT_REAL_FLOAT
typedef float keepout_real;
#define keepout_state keepout_state_f32
#define keepout_reference keepout_reference_f32
#define keepout_cone keepout_cone_f32
#define keepout_cone_set keepout_cone_set_f32
#define keepout_cone_motion keepout_cone_motion_f32
#define keepout_ftsmc_config keepout_ftsmc_config_f32
#define keepout_kulumani_lee_config keepout_kulumani_lee_config_f32
#define keepout_geometric_pd_config keepout_geometric_pd_config_f32
#define keepout_law keepout_law_f32
#define keepout_diagnostics keepout_diagnostics_f32
#define keepout_output keepout_output_f32
#define keepout_safety_config keepout_safety_config_f32
#define keepout_safety_filter keepout_safety_filter_f32
#define keepout_safety_step keepout_safety_step_f32
#define keepout_ftsmc_config_default keepout_ftsmc_config_default_f32
#define keepout_kulumani_lee_config_default keepout_kulumani_lee_config_default_f32
#define keepout_geometric_pd_config_default keepout_geometric_pd_config_default_f32
#define keepout_law_init_ftsmc keepout_law_init_ftsmc_f32
#define keepout_law_init_kulumani_lee keepout_law_init_kulumani_lee_f32
#define keepout_law_init_geometric_pd keepout_law_init_geometric_pd_f32
#define keepout_law_reset keepout_law_reset_f32
#define keepout_law_update keepout_law_update_f32
#define keepout_law_set_cones keepout_law_set_cones_f32
#define keepout_law_internal_state keepout_law_internal_state_f32
#define keepout_law_set_internal_state keepout_law_set_internal_state_f32
#define keepout_law_internal_state_rate keepout_law_internal_state_rate_f32
#define keepout_ftsmc_smallest_lambda keepout_ftsmc_smallest_lambda_f32
#define keepout_safety_filter_init keepout_safety_filter_init_f32
#define keepout_safety_filter_apply keepout_safety_filter_apply_f32
/** Bytes of an instance's storage: enough for any law or filter in this scalar, checked at compile time. */
#define KEEPOUT_LAW_STORAGE_BYTES 4096
#define KEEPOUT_FILTER_STORAGE_BYTES 2048
#else
typedef double keepout_real;
#define KEEPOUT_LAW_STORAGE_BYTES 8192
#define KEEPOUT_FILTER_STORAGE_BYTES 4096
#endif

#ifdef __cplusplus
extern "C" {
#endif

/** Most constraints (keep-out cones and keep-in zones) a cone set holds (the C++ kMaxCones). */
#define KEEPOUT_MAX_CONES 16
/** Most sensors a cone set holds (the C++ kMaxSensors). */
#define KEEPOUT_MAX_SENSORS 8

typedef enum keepout_status {
  KEEPOUT_OK = 0,
  /* The state is outside the law's domain: the torque is zero (the C++ DomainStatus). */
  KEEPOUT_ANTIPODAL = 1,        /* tr R_e = -1: the attitude error e_r is undefined */
  KEEPOUT_INSIDE_CONE = 2,      /* a sensor is in (or on) a keep-out cone, or outside (or on) a keep-in zone */
  KEEPOUT_PSI_MAX_REACHED = 3,  /* Psi >= Psi_max: the barrier radius rho may vanish */
  KEEPOUT_NON_FINITE = 4,       /* a NaN or infinite input (state, reference, time or torque) */
  /* Misuse: nothing was computed and the outputs were not written. */
  KEEPOUT_INVALID_ARGUMENT = 16, /* init: a config field outside its domain (see the error text) */
  KEEPOUT_NULL_POINTER = 17,     /* a required pointer is NULL */
  KEEPOUT_NOT_INITIALISED = 18,  /* the instance was not filled by its init function, or by another kind's */
  KEEPOUT_WRONG_LAW = 19         /* the function needs another law (e.g. the internal state of ftsmc) */
} keepout_status;

/** The library's version, "major.minor.patch". (These two carry no scalar: one function for both.) */
const char* keepout_version(void) KEEPOUT_NOEXCEPT;
/** A status's name, e.g. "inside_cone" (the C++ toString spelling); "unknown" for any other value.
 *  It takes an int, as out->diag.status is, so that any value is defined input. */
const char* keepout_status_string(int32_t status) KEEPOUT_NOEXCEPT;

/* ---- inputs -------------------------------------------------------------- */

typedef struct keepout_state {
  keepout_real R_NB[3][3];     /* body -> inertial, a rotation (orthonormal, det +1) [-] */
  keepout_real omega_BN_B[3];  /* body rate w.r.t. inertial, body frame [rad/s] */
} keepout_state;

typedef struct keepout_reference {
  keepout_real R_ND[3][3];         /* desired -> inertial, a rotation [-] */
  keepout_real omega_DN_D[3];      /* desired rate omega_d, desired frame [rad/s] */
  keepout_real omega_dot_DN_D[3];  /* d(omega_d)/dt, desired frame [rad/s^2] */
} keepout_reference;

/** keepout_cone.kind (docs/constraints.md, C2). */
typedef enum keepout_constraint_kind {
  KEEPOUT_KEEP_OUT = 0, /* the sensor's boresight must stay more than half_angle_rad from the axis */
  KEEPOUT_KEEP_IN = 1   /* the sensor's boresight must stay less than half_angle_rad from the axis */
} keepout_constraint_kind;

typedef struct keepout_cone {
  keepout_real axis_N[3];       /* the zone's axis y'_i at t = 0, inertial frame, finite and non-zero (normalised at init) [-] */
  keepout_real half_angle_rad;  /* theta_i, in (0, pi) [rad] */
  int32_t kind;                 /* KEEPOUT_KEEP_OUT (0, the zero default) or KEEPOUT_KEEP_IN */
  int32_t sensor;               /* the constrained sensor, 0 .. sensor_count - 1 */
  keepout_real axis_rate_N[3];  /* the axis's constant turn rate, inertial frame, finite; zero: a fixed axis [rad/s] */
} keepout_cone;

typedef struct keepout_cone_set {
  int32_t sensor_count;                            /* sensors used, 1 .. KEEPOUT_MAX_SENSORS */
  keepout_real sensors_B[KEEPOUT_MAX_SENSORS][3];  /* each sensor's boresight g_k, body frame, finite and non-zero
                                                      (normalised at init) [-] */
  int32_t count;                                   /* constraints used, 0 .. KEEPOUT_MAX_CONES */
  keepout_cone cones[KEEPOUT_MAX_CONES];
} keepout_cone_set;

/* ---- the laws (docs/theory.md; the C++ configs of include/keepout/control/) */

typedef enum keepout_ftsmc_variant {
  KEEPOUT_FTSMC = 0,                /* `ftsmc`: the paper's law with its cones */
  KEEPOUT_FTSMC_UNCONSTRAINED = 1,  /* `ftsmc-unconstrained`: Psi = Psi_x, the cones ignored */
  KEEPOUT_FTSMC_TRACKING = 2        /* `ftsmc-tracking`: moving cone axes and the kappa shift (T22-T24) */
} keepout_ftsmc_variant;

/* The paper's law, eq. (control_law). keepout_ftsmc_config_default gives the C++ defaults. */
typedef struct keepout_ftsmc_config {
  int32_t variant;                /* a keepout_ftsmc_variant */
  keepout_real inertia_B[3][3];   /* I, symmetric positive-definite [kg*m^2] */
  keepout_real alpha;             /* barrier weight, > 0 [-] */
  keepout_real beta1, beta2;      /* sliding gains, > 0 [rad/s] */
  keepout_real p;                 /* in (0, 1) [-] */
  keepout_real q;                 /* > 1 [-] */
  keepout_real epsilon;           /* regularisation radius of f_p, > 0 [-] */
  keepout_real beta3;             /* reaching gain on |S|^p1, > 0 [N*m/(rad/s)^p1] */
  keepout_real beta4;             /* reaching gain on |S|^q1, > 0 [N*m/(rad/s)^q1] */
  keepout_real p1;                /* in (0, 1) [-] */
  keepout_real q1;                /* > 1 [-] */
  keepout_real lambda;            /* barrier rate of rho, > 0 [1/s] (keepout_ftsmc_smallest_lambda helps choose it) */
  keepout_real psi_max;           /* Psi_max, > 0 [-] */
  keepout_real boundary_layer;    /* phi >= 0 [rad/s]; 0 = the paper's sgn */
  keepout_real tau_bar_d;         /* disturbance bound in gamma, >= 0 [N*m] */
  keepout_real tracking_epsilon;  /* eps_k of the kappa shift, > 0 [-] */
} keepout_ftsmc_config;

/* The constrained adaptive law of Kulumani and Lee (IJCAS 2017). */
typedef struct keepout_kulumani_lee_config {
  keepout_real inertia_B[3][3];  /* J, symmetric positive-definite [kg*m^2] */
  keepout_real G[3];             /* diagonal of G, each > 0 [-] */
  keepout_real kp;               /* attitude gain, > 0 [N*m] */
  keepout_real kv;               /* rate gain, > 0 [N*m*s/rad] */
  keepout_real alpha;            /* barrier weight, > 0 [-] */
  keepout_real kd;               /* adaptation gain, > 0 [N*m/rad] */
  keepout_real c;                /* e_R weight of the update law, > 0 [rad/s] */
  int32_t adaptive;              /* 1: feed the estimate delta_hat back; 0: only learn it */
} keepout_kulumani_lee_config;

/* Lee's unconstrained geometric PD tracking law (ACC 2012). */
typedef struct keepout_geometric_pd_config {
  keepout_real inertia_B[3][3];  /* J, symmetric positive-definite [kg*m^2] */
  keepout_real kR;               /* attitude gain, > 0 [N*m] */
  keepout_real kW;               /* rate gain, > 0 [N*m*s/rad] */
} keepout_geometric_pd_config;

/** The C++ defaults of each config. ftsmc: FtsmcConfig{} with variant
 *  KEEPOUT_FTSMC (a NULL pointer is ignored). The baselines' gains scale
 *  with the inertia (docs/scenario.md): set config->inertia_B first, and
 *  the other fields are filled from it; KEEPOUT_INVALID_ARGUMENT (nothing
 *  written) unless it is symmetric positive-definite. */
void keepout_ftsmc_config_default(keepout_ftsmc_config* config) KEEPOUT_NOEXCEPT;
keepout_status keepout_kulumani_lee_config_default(keepout_kulumani_lee_config* config) KEEPOUT_NOEXCEPT;
keepout_status keepout_geometric_pd_config_default(keepout_geometric_pd_config* config) KEEPOUT_NOEXCEPT;

/* Caller-owned storage of one law. Fill it with one of the init functions. */
typedef struct keepout_law {
  union {
    long double align_; /* the strictest alignment C99 offers */
    unsigned char bytes[KEEPOUT_LAW_STORAGE_BYTES];
  } opaque_;
} keepout_law;

/** Each init checks every field of config and cones, and on success leaves
 *  law reset (the C++ reset()). On KEEPOUT_INVALID_ARGUMENT, when error is
 *  not NULL, it writes a one-line message naming the field, its value and
 *  what is allowed into error[0 .. error_size - 1], NUL-terminated. The law
 *  is then not initialised. geometric-pd takes no cones. */
keepout_status keepout_law_init_ftsmc(keepout_law* law, const keepout_ftsmc_config* config,
                                      const keepout_cone_set* cones, char* error, size_t error_size) KEEPOUT_NOEXCEPT;
keepout_status keepout_law_init_kulumani_lee(keepout_law* law, const keepout_kulumani_lee_config* config,
                                             const keepout_cone_set* cones, char* error, size_t error_size) KEEPOUT_NOEXCEPT;
keepout_status keepout_law_init_geometric_pd(keepout_law* law, const keepout_geometric_pd_config* config,
                                             char* error, size_t error_size) KEEPOUT_NOEXCEPT;

/** Clears the law's internal state (caches, kulumani-lee's estimate). */
keepout_status keepout_law_reset(keepout_law* law) KEEPOUT_NOEXCEPT;

typedef struct keepout_diagnostics {
  int32_t status;           /* a keepout_status: KEEPOUT_OK or why the torque is zero */
  int32_t cone;             /* offending (or closest) cone, 0-based, -1 if none */
  keepout_real tr_Re;       /* tr R_e [-] */
  keepout_real psi;         /* Psi of the law that ran [-] */
  keepout_real psi_x;       /* attractive part [-] */
  keepout_real psi_y;       /* barrier sum [-] */
  keepout_real rho;         /* barrier radius on |S| [rad/s] */
  keepout_real rho_dot;     /* d rho / dt along the flow [rad/s^2] */
  keepout_real gamma;       /* switching gain [N*m] */
  keepout_real h;           /* Psi_max - Psi [-] */
  keepout_real e_r[3];      /* attitude error vector [-] */
  keepout_real e_w[3];      /* rate error, body frame [rad/s] */
  keepout_real S[3];        /* sliding variable [rad/s] */
  keepout_real e_r_dot[3];  /* d e_r / dt [1/s] */
} keepout_diagnostics;

typedef struct keepout_output {
  keepout_real tau_B[3];  /* commanded torque, body frame [N*m]; zero unless diag.status == KEEPOUT_OK */
  keepout_diagnostics diag;
} keepout_output;

/** The torque at time t [s] for state x and reference ref (the C++
 *  update()). Domain: every input finite, R_NB and R_ND rotations (not
 *  checked: an estimator's attitude must be re-orthonormalised by the
 *  caller). Outside the law's domain the torque is zero and the status
 *  (returned, and in out->diag.status) says why; never a NaN. Returns a
 *  misuse status, without writing out, for a NULL pointer or an
 *  uninitialised law. */
keepout_status keepout_law_update(keepout_law* law, const keepout_state* x, const keepout_reference* ref, keepout_real t,
                                  keepout_output* out) KEEPOUT_NOEXCEPT;

/** A constraint where a moving sky puts it at one instant (the C++
 *  ConeMotion): the zone as stated (a keep-in zone's own axis and
 *  half-angle), with its rates, inertial frame. */
typedef struct keepout_cone_motion {
  keepout_real axis_N[3];           /* the axis y'_i, finite and non-zero (normalised) [-] */
  keepout_real axis_rate_N[3];      /* w_i, dy'_i/dt = w_i x y'_i (y'_i x dy'_i/dt for a body), finite [rad/s] */
  keepout_real axis_rate_dot_N[3];  /* dw_i/dt (y'_i x d^2y'_i/dt^2 for a body), finite [rad/s^2] */
  keepout_real half_angle_rad;      /* theta_i, in [1e-3 deg, pi) [rad] */
  keepout_real half_angle_rate;     /* d theta_i/dt, finite [rad/s] */
  keepout_real half_angle_accel;    /* d^2 theta_i/dt^2, finite [rad/s^2] */
} keepout_cone_motion;

/** The law's constraints where the sky puts them at time t [s] (the C++
 *  setCones; docs/theory.md, T35): motions[i] for constraint i of the set
 *  the law was built with, whose kinds and sensors are kept; used from the
 *  next update on, each axis turning at its rate from t. count must be the
 *  law's constraint count (any 0 .. KEEPOUT_MAX_CONES for geometric-pd,
 *  which ignores the cones); motions may be NULL when count is 0.
 *  KEEPOUT_INVALID_ARGUMENT with the one-line message (as init's) for a
 *  field outside its domain or a non-finite t, the law unchanged. */
keepout_status keepout_law_set_cones(keepout_law* law, const keepout_cone_motion* motions, int32_t count,
                                     keepout_real t, char* error, size_t error_size) KEEPOUT_NOEXCEPT;

/** The law's continuous internal state z, e.g. kulumani-lee's disturbance
 *  estimate delta_hat [N*m], which the caller integrates with
 *  dz/dt = keepout_law_internal_state_rate(...) between updates (the
 *  simulator does so by RK4 with the plant). Laws without one give
 *  KEEPOUT_WRONG_LAW. */
keepout_status keepout_law_internal_state(const keepout_law* law, keepout_real z[3]) KEEPOUT_NOEXCEPT;
keepout_status keepout_law_set_internal_state(keepout_law* law, const keepout_real z[3]) KEEPOUT_NOEXCEPT;
/** dz/dt at (x, z, ref, t). KEEPOUT_NON_FINITE with zero for a non-finite input; otherwise
 *  KEEPOUT_OK, with zero outside the law's domain (keepout_law_update at the same state
 *  gives that status). */
keepout_status keepout_law_internal_state_rate(const keepout_law* law, const keepout_state* x, const keepout_real z[3],
                                               const keepout_reference* ref, keepout_real t, keepout_real z_dot[3]) KEEPOUT_NOEXCEPT;

/** ftsmc only: the smallest lambda [1/s] with |S(0)| <= rho(0) at (x, ref),
 *  or 0 when every lambda >= 0 gives it (the C++ smallestLambda; `lambda =
 *  "auto"` takes 1.05 times it), finite. Domain: x admissible, Psi(R_e) <
 *  psi_max; outside it, that status, and KEEPOUT_NON_FINITE for a non-finite
 *  input or a lambda that overflows; *lambda_smallest is then not written. */
keepout_status keepout_ftsmc_smallest_lambda(keepout_law* law, const keepout_state* x, const keepout_reference* ref,
                                             keepout_real* lambda_smallest) KEEPOUT_NOEXCEPT;

/* ---- the safety filter (docs/safety.md) -------------------------------------- */

typedef struct keepout_safety_config {
  keepout_real inertia_B[3][3];    /* J, symmetric positive-definite [kg*m^2] */
  keepout_real max_torque_B[3];    /* the actuator box U_k, each finite and > 0 [N*m] */
  keepout_real disturbance_bound;  /* d_bar, >= 0 and < min_k U_k [N*m] */
  int32_t stored_momentum;         /* 1 with reaction wheels: apply's h_w enters the hold margin (S8) */
  keepout_real buffer_rad;         /* beta, extra angle kept from every cone edge, >= 0 [rad] */
  keepout_real alpha;              /* class-K rate, in (0, 1/control_period] [1/s] */
  keepout_real control_period;     /* the period the filtered torque is held, > 0 [s] */
} keepout_safety_config;

/* Caller-owned storage of one filter. Fill it with keepout_safety_filter_init. */
typedef struct keepout_safety_filter {
  union {
    long double align_;
    unsigned char bytes[KEEPOUT_FILTER_STORAGE_BYTES];
  } opaque_;
} keepout_safety_filter;

typedef struct keepout_safety_step {
  keepout_real tau_B[3];  /* the torque to apply, inside the box [N*m] */
  keepout_real h_min;     /* braking barrier min_i H_i at the step (S3) [rad] */
  int32_t cone;           /* the cone of h_min, 0-based; -1 without cones */
  int32_t active;         /* 1: the barrier row changed the torque, or no torque satisfied it */
  int32_t infeasible;     /* 1: no torque in the box kept the row; the best braking torque was applied (S7) */
  int32_t clipped;        /* 1: the law's torque was outside the box */
} keepout_safety_step;

/** Checks every field (errors as for the laws' init). */
keepout_status keepout_safety_filter_init(keepout_safety_filter* filter, const keepout_safety_config* config,
                                          const keepout_cone_set* cones, char* error, size_t error_size) KEEPOUT_NOEXCEPT;

/** The filtered torque for the law's torque tau_nom_B [N*m] at state x (the
 *  C++ SafetyFilter::apply), held over the next control period: tau_nom_B
 *  itself when it is in the box and keeps the barrier. h_w is |G h|, the
 *  wheels' stored momentum [N*m*s] (0 without wheels). Domain: finite x
 *  (R_NB a rotation), tau_nom_B and h_w >= 0. A non-finite input gives
 *  KEEPOUT_NON_FINITE with zero torque and flags; a negative h_w gives
 *  KEEPOUT_INVALID_ARGUMENT, with out not written. */
keepout_status keepout_safety_filter_apply(const keepout_safety_filter* filter, const keepout_state* x,
                                           const keepout_real tau_nom_B[3], keepout_real h_w, keepout_safety_step* out) KEEPOUT_NOEXCEPT;

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* KEEPOUT_KEEPOUT_H */
