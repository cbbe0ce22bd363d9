/* LCM channel names of a pfr run, shared by the firmware's host port (C) and the host tools (C++).
 */
/* SPDX-License-Identifier: MIT */
#ifndef PFR_CHANNELS_H
#define PFR_CHANNELS_H

#define PFR_CH_STATE "PFR_STATE"         /* sensor_state_t, plant -> MCU */
#define PFR_CH_COMMAND "PFR_COMMAND"     /* drive_command_t, MCU -> plant */
#define PFR_CH_CONFIG "PFR_CONFIG"       /* mcu_config_t, host -> MCU */
#define PFR_CH_WAYPOINTS "PFR_WAYPOINTS" /* waypoint_chunk_t, host -> MCU */
#define PFR_CH_CONTROL "PFR_CONTROL"     /* mcu_control_t, host -> MCU */
#define PFR_CH_STATUS "PFR_STATUS"       /* mcu_status_t, MCU -> host */
#define PFR_CH_TRUTH "PFR_TRUTH"         /* plant_truth_t, written to the run log only */
#define PFR_CH_RUN_INFO "PFR_RUN_INFO"   /* run_info_t, first event of every run log */
#define PFR_CH_RUN_END "PFR_RUN_END"     /* run_end_t, last event of every run log (v3) */

#endif
