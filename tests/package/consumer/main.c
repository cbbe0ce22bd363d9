/* A program outside pfr using the firmware core (tests/package): fix.h on values its comments fix,
 * and ctl on one waypoint against a simple plant; exit status 0 when every check holds. */
/* SPDX-License-Identifier: MIT */
#include <stdbool.h>
#include <stdio.h>

#include <pfr/fw/ctl.h>
#include <pfr/fw/fix.h>

static int failures;

static void check(bool ok, const char *what) {
    if (!ok) {
        fprintf(stderr, "FAIL: %s\n", what);
        failures++;
    }
}

/* No libm, so that `cc main.c $(pkg-config --cflags --libs pfr_fw_core)` links as it is. */
static double to_double(q16_t v) {
    return (double)v / 65536.0;
}
static q16_t from_double(double v) {
    return (q16_t)(v * 65536.0 + (v < 0.0 ? -0.5 : 0.5));
}
static double abs_d(double v) {
    return v < 0.0 ? -v : v;
}

/* fix.h: rounding to nearest, and saturation instead of wrap-around or an error value. */
static void check_fix(void) {
    check(q16_sqrt(q16_from_int(4)) == q16_from_int(2), "q16_sqrt(4) == 2");
    /* sqrt(2) * 2^16 = 92681.90: the nearest q16 is 92682 */
    check(q16_sqrt(q16_from_int(2)) == 92682, "q16_sqrt(2) == 92682 LSB");
    check(q16_sqrt(-Q16_ONE) == 0, "q16_sqrt(negative) == 0");
    /* 2^16 / 3 = 21845.33 LSB */
    check(q16_div_sat(Q16_ONE, q16_from_int(3)) == 21845, "q16_div_sat(1, 3) == 21845 LSB");
    check(q16_div_sat(Q16_ONE, 0) == Q16_MAX, "q16_div_sat(1, 0) == Q16_MAX");
    check(q16_div_sat(-Q16_ONE, 0) == Q16_MIN, "q16_div_sat(-1, 0) == Q16_MIN");
    check(q16_mul_sat(Q16_MAX, q16_from_int(2)) == Q16_MAX, "q16_mul_sat saturates");
}

/* ctl: GIVEN the default configuration and a double-integrator plant with 90 % of the model's KM,
 * WHEN one waypoint per joint is run to the end of the path, THEN the sequencer reaches DONE
 * within 0.1 s, no drive exceeds VSAT, and every joint ends near its waypoint. */
static void check_ctl(void) {
    static ctl_t c; /* ~2 KB: static, as on the MCU */
    ctl_config_t cfg;
    ctl_config_default(&cfg);
    const q16_t zero[CTL_MAX_JOINTS] = {0};

    ctl_config_t bad = cfg;
    bad.version = CTL_CONFIG_VERSION + 1u;
    check(ctl_init(&c, &bad, zero) == CTL_ERR_VERSION, "ctl_init rejects another config version");
    check(ctl_init(&c, &cfg, zero) == CTL_OK, "ctl_init(ctl_config_default) == CTL_OK");

    const double target[3] = {0.5, -0.3, 0.2}; /* motor rad */
    q16_t wp[CTL_MAX_JOINTS] = {0};
    for (uint32_t j = 0; j < cfg.num_joints && j < 3u; j++) {
        wp[j] = from_double(target[j]);
    }
    check(ctl_push_waypoint(&c, wp) == SEQ_OK, "ctl_push_waypoint == SEQ_OK");
    ctl_end_of_path(&c);
    ctl_start(&c);

    const double dt = (double)cfg.tick_ns * 1e-9;
    double pos[CTL_MAX_JOINTS] = {0}, vel[CTL_MAX_JOINTS] = {0};
    ctl_input_t in = {{0}, {0}};
    ctl_output_t out;
    bool volt_ok = true;
    uint32_t t = 0;
    for (; t < 2000u; t++) { /* 2000 ticks of 50 us = 0.1 s; 0.5 rad needs about 0.02 s */
        ctl_tick(&c, &in, &out);
        if (out.state != (uint32_t)SEQ_RUNNING) {
            break;
        }
        for (uint32_t j = 0; j < cfg.num_joints; j++) {
            const double v = to_double(out.volt[j]);
            volt_ok = volt_ok && abs_d(v) <= to_double(cfg.joint[j].vsat);
            const double v0 = vel[j];
            vel[j] += 0.9 * to_double(cfg.joint[j].km) * v * dt;
            pos[j] += 0.5 * (v0 + vel[j]) * dt;
            in.pos[j] = from_double(pos[j]);
            in.vel[j] = from_double(vel[j]);
        }
    }
    printf("ctl: state %u after %u ticks; joints at", (unsigned)out.state, (unsigned)t);
    for (uint32_t j = 0; j < cfg.num_joints; j++) {
        printf(" %.5f", pos[j]);
    }
    printf(" rad\n");
    check(out.state == (uint32_t)SEQ_DONE, "the sequencer reaches DONE within 0.1 s");
    check(volt_ok, "every drive voltage within +-VSAT");
    for (uint32_t j = 0; j < cfg.num_joints && j < 3u; j++) {
        /* The position method advances once |R - C| < VALMIN (1 mrad) on the model, which is
         * resynchronised to the plant every T; 10 mrad leaves room for the model's lag. */
        check(abs_d(pos[j] - target[j]) < 0.01, "joint within 10 mrad of its waypoint");
    }
}

int main(void) {
    check_fix();
    check_ctl();
    if (failures != 0) {
        fprintf(stderr, "pfr_consumer: %d check(s) failed\n", failures);
        return 1;
    }
    printf("pfr_consumer: PASS\n");
    return 0;
}
