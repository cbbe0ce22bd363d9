/* The MCU application: turns configuration, waypoint chunks, control and sensor messages into
 * controller calls and drive commands. Transport-agnostic: ports move bytes (app_dispatch), SIL
 * calls the handlers with decoded messages. */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_APP_H
#define PFR_APP_H

#include <stdbool.h>
#include <stdint.h>

#include "ctl.h"
#include "hal.h"
#include "pfr_drive_command_t.h"
#include "pfr_mcu_config_t.h"
#include "pfr_mcu_control_t.h"
#include "pfr_mcu_status_t.h"
#include "pfr_sensor_state_t.h"
#include "pfr_waypoint_chunk_t.h"

/* Watchdog default: no sensor state for this long while running -> drive off. Unit us; range
 * 1000..10^7. */
#define APP_WATCHDOG_US_DEFAULT 200000u

typedef struct {
    ctl_t ctl;
    bool configured;
    int32_t run_id;
    int8_t config_status;
    int32_t chunk_ack;            /* last chunk applied in order, -1 before the first */
    int64_t next_tick;            /* the sensor tick the app expects next */
    pfr_drive_command_t last_cmd; /* answer to tick next_tick - 1, re-sent on a repeated state */
    bool have_last;
    /* Watchdog. */
    uint32_t watchdog_us;
    bool watchdog_armed; /* a state arrived and the run is going */
    uint32_t last_state_us;
    int32_t watchdog_trips;
    /* Counters of ignored input. */
    int32_t rx_rejected;
    int32_t rx_stale;
    /* ctl_tick's cost since the configuration, in hal_cycles() counts (when the port has a
     * counter): the counter's own read cost, measured at app_init, is subtracted. */
    uint32_t cycles_overhead;
    uint32_t tick_cycles_max;
    uint64_t tick_cycles_sum;
    uint64_t tick_cycles_n;
    uint8_t tx_buf[512]; /* encoding buffer for replies (the largest message is 481 B) */
} app_t;

void app_init(app_t *a, uint32_t watchdog_us);

/* Handlers. Each fills *status with the MCU status to publish in reply. */
void app_on_config(app_t *a, const pfr_mcu_config_t *m, pfr_mcu_status_t *status);
void app_on_chunk(app_t *a, const pfr_waypoint_chunk_t *m, pfr_mcu_status_t *status);
void app_on_control(app_t *a, const pfr_mcu_control_t *m, pfr_mcu_status_t *status);
/* Runs one controller tick for state k == next_tick and fills *cmd; for a repeat of the last
 * state (k == next_tick - 1, the plant re-requesting a lost command) fills the cached command.
 * Returns true when *cmd is to be sent; false for a stale or foreign state (counted). */
bool app_on_state(app_t *a, const pfr_sensor_state_t *m, uint32_t now_us, pfr_drive_command_t *cmd);
/* What app_poll_watchdog found. */
typedef enum {
    APP_WD_NONE = 0, /* a state came within watchdog_us, or the watchdog is not armed */
    /* The run was going and no state came for watchdog_us: the controller faults with EXTERNAL
     * (every later command is 0 V, RESUME goes on), the trip is counted; send *status and *off. */
    APP_WD_TRIP,
    /* The run had ended (DONE or FAULT) and no state came for watchdog_us, as after a run's last
     * tick: the drive goes off (send *off, 0 V, the state as it is), no fault, nothing counted. */
    APP_WD_END,
} app_watchdog_t;
/* Polls the watchdog (armed by each state answered, disarmed when it fires); on TRIP fills
 * *status, on TRIP and END the 0 V command *off (the last command with its volts zeroed). */
app_watchdog_t app_poll_watchdog(app_t *a, uint32_t now_us, pfr_mcu_status_t *status,
                                 pfr_drive_command_t *off);
void app_status(const app_t *a, uint32_t now_us, pfr_mcu_status_t *status);

/* Decodes one message of channel ch and handles it; encodes the replies and sends them with
 * hal_send. Undecodable or malformed messages are counted (rx_rejected) and ignored. */
void app_dispatch(app_t *a, hal_channel_t ch, const uint8_t *buf, uint32_t len, uint32_t now_us);

/* What the main loop does after each receive (a message or a timeout) at now_us: polls the
 * watchdog and sends what it asks for (on TRIP a console line, the status and the 0 V command; on
 * END the 0 V command), and a status heartbeat when 100 ms have passed since *last_status_us
 * (then set to now_us), so the host sees acks even if one was lost. */
void app_service(app_t *a, uint32_t now_us, uint32_t *last_status_us);

/* The MCU main loop over the HAL: receive, dispatch, watchdog, a status heartbeat every 100 ms.
 * Never returns; a transport error is counted in rx_rejected. */
void app_run(app_t *a);

#endif
