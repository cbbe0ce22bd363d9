/* Default configuration: the parameters of the ROBSIM2T listing (Goodway 1987, App. C). */
/* SPDX-License-Identifier: MIT */
#include "config.h"

#include <string.h>

void ctl_config_default(ctl_config_t *cfg) {
    memset(cfg, 0, sizeof(*cfg));
    cfg->version = CTL_CONFIG_VERSION;
    cfg->num_joints = 3u;
    cfg->tick_ns = 50000u;    /* DELT = 0.00005 */
    cfg->sample_divider = 5u; /* T = 0.00025 */
    cfg->method = (uint32_t)SEQ_METHOD_POSITION;
    cfg->excitation = (uint32_t)SEQ_EXC_STEP;
    cfg->tv_ticks = 150u;    /* TV1 = 0.0075 s */
    cfg->tstep_ticks = 160u; /* 0.008 s: the velocity-method circle, Ch. VI */
    cfg->adapt_km = 0u;      /* off: see issue 3 (Y axis 1.0 step drops to ~18 ms with it on) */
    cfg->resync_always = 0u; /* the listing's SAMPLE section */
    cfg->profile = (uint32_t)SERVO_PROFILE_THESIS;
    cfg->valmin = Q16_RATIO(1, 1000);         /* VALMIN = 0.001 rad (66 LSB = 0.001007) */
    cfg->pos_limit = Q16_RATIO(100531, 1000); /* 2*pi*16 rad */
    static const q16_t km[3] = {Q16_RATIO(5929, 100), Q16_RATIO(9025, 100), Q16_RATIO(7744, 100)};
    for (uint32_t j = 0; j < CTL_MAX_JOINTS; j++) {
        servo_params_t *p = &cfg->joint[j];
        p->k = Q16_ONE;              /* K = 1.0 */
        p->k1 = Q16_RATIO(6, 10);    /* K1 = 0.6 */
        p->k2 = 10000 * Q16_ONE;     /* K2 = 10000 */
        p->km = km[j % 3u];          /* KM1..3 */
        p->vsat = 150 * Q16_ONE;     /* VSAT = 150 V */
        p->alpha = Q16_RATIO(9, 10); /* PTOS (not the thesis'): see servo.c */
        p->omega = 2000 * Q16_ONE;
    }
}
