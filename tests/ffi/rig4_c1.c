/* The C side of tests/ffi: controller c1 of rig4 through its C ABI
 * (generated/rig4-ffi/include/hydrac_rig4.h, libhydrac_rig4_ffi.a).
 *
 *   rig4_c1 trace FILE STEPS   steps from rest on deterministic inputs and
 *                              writes, per step, the measurement, reference,
 *                              status and command as raw doubles to FILE
 *   rig4_c1 errors             NULL pointers, NaN/inf inputs and an
 *                              uninitialized state return their codes and
 *                              leave the state unchanged (and the
 *                              command closed)
 *   rig4_c1 bench STEPS        prints the mean time of one step (clock_gettime)
 *
 * Exit status 0 when everything went as expected. */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "hydrac_rig4.h"

#define DOF HYDRAC_RIG4_DOF
#define PERIOD (1.0 / 300.0)

/* rig4's mid-range pose (hydrac_rig4::c1::REST_POSITION). */
static const double REST[DOF] = {0.5, 0.34906585039886584, -1.1344640137963142,
                                 -0.5235987755982989};

/* Deterministic inputs at step k: the joints move on slow sines around the
 * rest pose, the reference leads them a little, the chambers breathe. */
static void inputs(long k, hydrac_rig4_measurement *m, hydrac_rig4_reference *r) {
    const double t = (double)k * PERIOD;
    m->time = t;
    for (int j = 0; j < DOF; j++) {
        const double w = 2.0 * 3.141592653589793 * (0.2 + 0.1 * j);
        const double a = 0.05 + 0.01 * j;
        const double phase = 0.3 * j;
        m->q[j] = REST[j] + a * sin(w * t + phase);
        m->p_head[j] = 4.0e6 + 1.0e6 * sin(0.7 * w * t + j);
        m->p_rod[j] = 3.0e6 + 0.8e6 * cos(0.9 * w * t + j);
        const double td = t + 0.01;
        r->q[j] = REST[j] + a * sin(w * td + phase);
        r->qd[j] = a * w * cos(w * td + phase);
        r->qdd[j] = -a * w * w * sin(w * td + phase);
        r->qddd[j] = -a * w * w * w * cos(w * td + phase);
    }
}

static int trace(const char *path, long steps) {
    FILE *f = fopen(path, "wb");
    if (!f) {
        perror(path);
        return 1;
    }
    hydrac_rig4_c1_state s;
    hydrac_rig4_measurement m;
    hydrac_rig4_reference r;
    hydrac_rig4_command u;
    if (hydrac_rig4_c1_init(&s) != HYDRAC_OK) {
        fprintf(stderr, "init failed\n");
        return 1;
    }
    inputs(0, &m, &r);
    if (hydrac_rig4_c1_reset(&s, &m) != HYDRAC_OK) {
        fprintf(stderr, "reset failed\n");
        return 1;
    }
    for (long k = 0; k < steps; k++) {
        inputs(k, &m, &r);
        const double status = (double)hydrac_rig4_c1_step(&s, &m, &r, &u);
        fwrite(&m, sizeof m, 1, f);
        fwrite(&r, sizeof r, 1, f);
        fwrite(&status, sizeof status, 1, f);
        fwrite(&u, sizeof u, 1, f);
    }
    return fclose(f) == 0 ? 0 : 1;
}

static int failures = 0;

static void expect(int got, int want, const char *what) {
    if (got != want) {
        fprintf(stderr, "FAIL %s: status %d, expected %d\n", what, got, want);
        failures++;
    } else {
        printf("ok   %s: status %d\n", what, got);
    }
}

static void expect_unchanged(const hydrac_rig4_c1_state *a, const hydrac_rig4_c1_state *b,
                             const char *what) {
    if (memcmp(a, b, sizeof *a) != 0) {
        fprintf(stderr, "FAIL %s: the state changed\n", what);
        failures++;
    } else {
        printf("ok   %s: state unchanged\n", what);
    }
}

static void expect_closed(const hydrac_rig4_command *u, const char *what) {
    for (int j = 0; j < DOF; j++) {
        if (u->u_head[j] != 0.0 || u->u_rod[j] != 0.0) {
            fprintf(stderr, "FAIL %s: valves not closed\n", what);
            failures++;
            return;
        }
    }
    printf("ok   %s: valves closed\n", what);
}

static int errors(void) {
    static hydrac_rig4_c1_state s, before, fresh;
    hydrac_rig4_measurement m;
    hydrac_rig4_reference r;
    hydrac_rig4_command u;
    if (sizeof s != HYDRAC_RIG4_STATE_SIZE) {
        fprintf(stderr, "FAIL sizeof state %zu != %d\n", sizeof s, HYDRAC_RIG4_STATE_SIZE);
        failures++;
    }
    expect(hydrac_rig4_c1_init(NULL), HYDRAC_NULL_POINTER, "init(NULL)");
    /* A zeroed (never initialized) state is refused. */
    memset(&fresh, 0, sizeof fresh);
    inputs(0, &m, &r);
    expect(hydrac_rig4_c1_step(&fresh, &m, &r, &u), HYDRAC_NOT_INITIALIZED, "step(uninitialized)");
    expect(hydrac_rig4_c1_reset(&fresh, &m), HYDRAC_NOT_INITIALIZED, "reset(uninitialized)");

    expect(hydrac_rig4_c1_init(&s), HYDRAC_OK, "init");
    expect(hydrac_rig4_c1_reset(&s, &m), HYDRAC_OK, "reset");
    for (long k = 0; k < 100; k++) {
        inputs(k, &m, &r);
        if (hydrac_rig4_c1_step(&s, &m, &r, &u) != HYDRAC_OK) {
            fprintf(stderr, "FAIL step %ld\n", k);
            failures++;
        }
    }
    memcpy(&before, &s, sizeof s);
    inputs(100, &m, &r);

    expect(hydrac_rig4_c1_step(NULL, &m, &r, &u), HYDRAC_NULL_POINTER, "step(state NULL)");
    expect_closed(&u, "step(state NULL)");
    u.u_head[0] = 0.5;
    expect(hydrac_rig4_c1_step(&s, NULL, &r, &u), HYDRAC_NULL_POINTER, "step(m NULL)");
    expect_closed(&u, "step(m NULL)");
    expect(hydrac_rig4_c1_step(&s, &m, NULL, &u), HYDRAC_NULL_POINTER, "step(r NULL)");
    expect(hydrac_rig4_c1_step(&s, &m, &r, NULL), HYDRAC_NULL_POINTER, "step(out NULL)");
    expect(hydrac_rig4_c1_reset(&s, NULL), HYDRAC_NULL_POINTER, "reset(m NULL)");
    expect(hydrac_rig4_c1_reset(NULL, &m), HYDRAC_NULL_POINTER, "reset(state NULL)");
    expect_unchanged(&s, &before, "after NULL pointers");

    hydrac_rig4_measurement bad_m = m;
    bad_m.p_rod[2] = NAN;
    u.u_rod[1] = -0.25;
    expect(hydrac_rig4_c1_step(&s, &bad_m, &r, &u), HYDRAC_NON_FINITE_INPUT, "step(p_rod NaN)");
    expect_closed(&u, "step(p_rod NaN)");
    bad_m = m;
    bad_m.time = INFINITY;
    expect(hydrac_rig4_c1_step(&s, &bad_m, &r, &u), HYDRAC_NON_FINITE_INPUT, "step(time inf)");
    hydrac_rig4_reference bad_r = r;
    bad_r.qddd[3] = -INFINITY;
    expect(hydrac_rig4_c1_step(&s, &m, &bad_r, &u), HYDRAC_NON_FINITE_INPUT, "step(qddd -inf)");
    bad_r = r;
    bad_r.q[0] = NAN;
    expect(hydrac_rig4_c1_step(&s, &m, &bad_r, &u), HYDRAC_NON_FINITE_INPUT, "step(q_d NaN)");
    bad_m = m;
    bad_m.q[1] = NAN;
    expect(hydrac_rig4_c1_reset(&s, &bad_m), HYDRAC_NON_FINITE_INPUT, "reset(q NaN)");
    expect_unchanged(&s, &before, "after non-finite inputs");

    /* (A misaligned pointer cannot be formed in C without undefined
     * behaviour; tests/ffi/main.rs passes one from Rust.) */
    /* The state still steps. */
    expect(hydrac_rig4_c1_step(&s, &m, &r, &u), HYDRAC_OK, "step after the errors");
    return failures == 0 ? 0 : 1;
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int bench(long steps) {
    static hydrac_rig4_measurement m[1000];
    static hydrac_rig4_reference r[1000];
    for (long k = 0; k < 1000; k++) {
        inputs(k, &m[k], &r[k]);
    }
    hydrac_rig4_c1_state s;
    hydrac_rig4_command u;
    double sink = 0.0;
    hydrac_rig4_c1_init(&s);
    hydrac_rig4_c1_reset(&s, &m[0]);
    const double t0 = now();
    for (long k = 0; k < steps; k++) {
        hydrac_rig4_c1_step(&s, &m[k % 1000], &r[k % 1000], &u);
        sink += u.u_head[0];
    }
    const double t1 = now();
    printf("c_step_ns %.1f\n", 1e9 * (t1 - t0) / (double)steps);
    printf("sink %g\n", sink);
    return 0;
}

int main(int argc, char **argv) {
    if (argc == 4 && strcmp(argv[1], "trace") == 0) {
        return trace(argv[2], atol(argv[3]));
    }
    if (argc == 2 && strcmp(argv[1], "errors") == 0) {
        return errors();
    }
    if (argc == 3 && strcmp(argv[1], "bench") == 0) {
        return bench(atol(argv[2]));
    }
    fprintf(stderr, "usage: %s trace FILE STEPS | errors | bench STEPS\n", argv[0]);
    return 2;
}
