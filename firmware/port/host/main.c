/* pfr-mcu: the firmware app as a Linux process speaking LCM (the simulated MCU). */
/* SPDX-License-Identifier: MIT */
#include <getopt.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <unistd.h>

#include "app.h"
#include "hal_host.h"

static void usage(FILE *f) {
    fprintf(
        f,
        "Usage: pfr-mcu [OPTIONS]\n"
        "The pfr firmware app behind the host HAL: answers every sensor state on PFR_STATE\n"
        "with one drive command on PFR_COMMAND (lock-step), takes configuration, waypoint\n"
        "chunks and control on PFR_CONFIG / PFR_WAYPOINTS / PFR_CONTROL, reports on PFR_STATUS.\n"
        "\n"
        "Options:\n"
        "  --lcm-url URL      LCM provider URL (default: LCM's default udpm multicast)\n"
        "  --watchdog-ms MS   drive 0 V and fault when no state arrives for MS ms once a run\n"
        "                     has ticked (also when done: the drive still holds position)\n"
        "                     (default 200; 1..10000)\n"
        "  --drop P           test only: drop each message in and out with probability P (0..0.5)\n"
        "  --dup P            test only: duplicate each message with probability P (0..0.5)\n"
        "  --seed N           seed of the drop/duplicate sequence (default 1)\n"
        "  --exit-with-parent end when the process that started this one ends (pfr run\n"
        "                     --mode hil uses it; a pfr-mcu started by hand serves run after run)\n"
        "  -q, --quiet        no \"ready\" line (faults and errors are still reported)\n"
        "  -h, --help         this help\n"
        "  --version          the version and the git commit it was built from\n"
        "\n"
        "pfr-mcu serves run after run until a signal ends it (SIGTERM: what pfr run and\n"
        "--exit-with-parent send). Exit status: 1 an error (LCM cannot be opened,\n"
        "--exit-with-parent with the parent already gone); 2 bad options.\n");
}

static int parse_prob(const char *s, double *out) {
    char *end = NULL;
    const double v = strtod(s, &end);
    if (end == s || *end != '\0' || !(v >= 0.0 && v <= 0.5)) {
        return -1;
    }
    *out = v;
    return 0;
}

/* The providers liblcm 1.3 knows: a URL naming another fails in lcm_create after a message of
 * its own; refused here as bad input instead. */
static int known_lcm_provider(const char *url) {
    static const char *const providers[] = {"udpm", "mpudpm", "tcpq", "memq", "file"};
    for (size_t i = 0; i < sizeof(providers) / sizeof(providers[0]); i++) {
        const size_t n = strlen(providers[i]);
        if (strncmp(url, providers[i], n) == 0 && strncmp(url + n, "://", 3) == 0) {
            return 1;
        }
    }
    return 0;
}

int main(int argc, char **argv) {
    static const struct option longopts[] = {
        {"lcm-url", required_argument, NULL, 'u'}, {"watchdog-ms", required_argument, NULL, 'w'},
        {"drop", required_argument, NULL, 'd'},    {"dup", required_argument, NULL, 'D'},
        {"seed", required_argument, NULL, 's'},    {"exit-with-parent", no_argument, NULL, 'P'},
        {"quiet", no_argument, NULL, 'q'},         {"help", no_argument, NULL, 'h'},
        {"version", no_argument, NULL, 'V'},       {NULL, 0, NULL, 0}};
    hal_host_options_t opt = {NULL, 0.0, 0.0, 1u};
    long watchdog_ms = 200;
    int exit_with_parent = 0;
    int quiet = 0;
    int c;
    while ((c = getopt_long(argc, argv, "hq", longopts, NULL)) != -1) {
        char *end = NULL;
        switch (c) {
        case 'V':
            printf("pfr-mcu %s\n", PFR_VERSION_STRING);
            return 0;
        case 'q':
            quiet = 1;
            break;
        case 'u':
            if (!known_lcm_provider(optarg)) {
                fprintf(stderr,
                        "pfr-mcu: --lcm-url: '%.200s' is not PROVIDER://... with a provider "
                        "liblcm has (udpm, mpudpm, tcpq, memq, file)\n",
                        optarg);
                return 2;
            }
            opt.lcm_url = optarg;
            break;
        case 'w':
            watchdog_ms = strtol(optarg, &end, 10);
            if (end == optarg || *end != '\0' || watchdog_ms < 1 || watchdog_ms > 10000) {
                fprintf(stderr, "pfr-mcu: --watchdog-ms: '%s' is not a whole number 1..10000\n",
                        optarg);
                return 2;
            }
            break;
        case 'd':
            if (parse_prob(optarg, &opt.drop_prob) != 0) {
                fprintf(stderr, "pfr-mcu: --drop: '%s' is not a probability 0..0.5\n", optarg);
                return 2;
            }
            break;
        case 'D':
            if (parse_prob(optarg, &opt.dup_prob) != 0) {
                fprintf(stderr, "pfr-mcu: --dup: '%s' is not a probability 0..0.5\n", optarg);
                return 2;
            }
            break;
        case 's':
            opt.seed = strtoull(optarg, &end, 10);
            if (end == optarg || *end != '\0') {
                fprintf(stderr, "pfr-mcu: --seed: '%s' is not a whole number\n", optarg);
                return 2;
            }
            break;
        case 'P':
            exit_with_parent = 1;
            break;
        case 'h':
            usage(stdout);
            return 0;
        default:
            usage(stderr);
            return 2;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "pfr-mcu: unexpected argument '%s'\n", argv[optind]);
        usage(stderr);
        return 2;
    }
    if (exit_with_parent) {
        /* SIGTERM when the parent dies; it may have died before this call (adopted by init). */
        if (prctl(PR_SET_PDEATHSIG, SIGTERM) != 0 || getppid() == 1) {
            fprintf(stderr, "pfr-mcu: --exit-with-parent: the parent is gone\n");
            return 1;
        }
    }
    signal(SIGPIPE, SIG_IGN);
    hal_host_set_options(&opt);
    hal_init();
    static app_t app;
    app_init(&app, (uint32_t)watchdog_ms * 1000u);
    if (!quiet) {
        hal_console("pfr-mcu: ready");
    }
    app_run(&app);
    return 1;
}
