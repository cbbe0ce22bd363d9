/* Coverage build only (PFR_COVERAGE, tests/fw_app/CMakeLists.txt): linked into pfr-mcu, so that
 * the SIGTERM (or SIGINT) that ends it writes its gcov counters first; then the signal ends the
 * process as before (the default action, the same exit status). pfr-mcu installs no handler of
 * its own for either signal. */
/* SPDX-License-Identifier: MIT */
#include <signal.h>
#include <string.h>

void __gcov_dump(void); /* libgcov */

static void dump_and_die(int sig) {
    __gcov_dump();
    signal(sig, SIG_DFL);
    raise(sig);
}

__attribute__((constructor)) static void install_gcov_dump_on_signal(void) {
    struct sigaction sa;
    memset(&sa, 0, sizeof(sa));
    sa.sa_handler = dump_and_die;
    sigemptyset(&sa.sa_mask);
    (void)sigaction(SIGTERM, &sa, NULL);
    (void)sigaction(SIGINT, &sa, NULL);
}
