// A pfr_mcu_config_t with the controller's defaults (config.h) for run `run`: the configuration
// message both fw_app tests send (the host's own builder, run/options.cpp, takes a RunSpec).
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <cstring>

extern "C" {
#include "app.h"
}

inline pfr_mcu_config_t default_config_msg(int32_t run) {
    ctl_config_t d;
    ctl_config_default(&d);
    pfr_mcu_config_t m;
    std::memset(&m, 0, sizeof(m));
    m.run_id = run;
    m.version = static_cast<int32_t>(d.version);
    m.num_joints = 3;
    m.tick_ns = static_cast<int32_t>(d.tick_ns);
    m.sample_divider = static_cast<int32_t>(d.sample_divider);
    m.tv_ticks = static_cast<int32_t>(d.tv_ticks);
    m.tstep_ticks = static_cast<int32_t>(d.tstep_ticks);
    m.valmin = d.valmin;
    m.pos_limit = d.pos_limit;
    for (int j = 0; j < 3; j++) {
        m.k[j] = d.joint[j].k;
        m.k1[j] = d.joint[j].k1;
        m.k2[j] = d.joint[j].k2;
        m.km[j] = d.joint[j].km;
        m.vsat[j] = d.joint[j].vsat;
        m.alpha[j] = d.joint[j].alpha;
        m.omega[j] = d.joint[j].omega;
    }
    return m;
}
