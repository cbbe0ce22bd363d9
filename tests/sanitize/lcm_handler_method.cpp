// Issue 16 finding 8: LCM's C++ API dispatching to a handler method, as pfr-plant, pfr run's HIL
// inbox, pfr-pil and the tests subscribe. GCC 12's UBSan vptr check miscompiled that dispatch
// ((subs->handler->*subs->handlerMethod)(...) in lcm/lcm-cpp-impl.hpp): the handler pointer came
// from a stale register and the first message crashed the process. Run in a private network
// namespace (tools/netns-run); exits 0 when both kinds of handler method got their message.
// SPDX-License-Identifier: MIT
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <string>

#include "pfr/drive_command_t.hpp"

namespace {

struct Handler {
    int raw = 0;
    int typed = 0;
    int64_t tick = -1;
    void on_raw(const lcm::ReceiveBuffer *, const std::string &) { raw++; }
    void on_typed(const lcm::ReceiveBuffer *, const std::string &, const pfr::drive_command_t *m) {
        typed++;
        tick = m->tick;
    }
};

} // namespace

int main() {
    lcm::LCM lc;
    if (!lc.good()) {
        std::fprintf(stderr, "lcm_handler_method: no LCM (run it under tools/netns-run)\n");
        return 2;
    }
    Handler h;
    lc.subscribe("PFR_SANITIZE_RAW", &Handler::on_raw, &h);
    lc.subscribe("PFR_SANITIZE_TYPED", &Handler::on_typed, &h);
    const char raw[4] = {1, 2, 3, 4};
    lc.publish("PFR_SANITIZE_RAW", raw, sizeof raw);
    pfr::drive_command_t cmd{};
    cmd.tick = 42;
    lc.publish("PFR_SANITIZE_TYPED", &cmd);
    for (int i = 0; i < 20 && (h.raw == 0 || h.typed == 0); i++) {
        lc.handleTimeout(100);
    }
    std::printf("lcm_handler_method: raw %d, typed %d (tick %lld)\n", h.raw, h.typed,
                static_cast<long long>(h.tick));
    return h.raw == 1 && h.typed == 1 && h.tick == 42 ? 0 : 1;
}
