/*
 * CAN mapping of the runtime (see craneruntime/canmap.h).
 */
#include <stddef.h>
#include <string.h>

#include "canmap_internal.h"
#include "craneruntime/canmap.h"
#include "craneruntime/wire_limits.h"

#define NMT_OPERATIONAL ((uint8_t)5U)
#define NMT_BOOTUP ((uint8_t)0U)
#define SYNC_COUNTER_MAX ((uint8_t)CRANE_SYNC_COUNTER_MAX)

/* The program's wire enumerations (generated from the DBC) must equal the codec's. */
_Static_assert((CRANE_WIRE_MODE_DISABLED == CRANE_MODE_DISABLED) && (CRANE_WIRE_MODE_MANUAL == CRANE_MODE_MANUAL) &&
               (CRANE_WIRE_MODE_AUTOMATIC == CRANE_MODE_AUTOMATIC), "Command.Mode");
_Static_assert((CRANE_WIRE_HOIST_HOLD == CRANE_HOIST_HOLD) && (CRANE_WIRE_HOIST_LENGTH == CRANE_HOIST_LENGTH) &&
               (CRANE_WIRE_HOIST_SPEED == CRANE_HOIST_SPEED), "HoistSetpoint.Mode");
_Static_assert((CRANE_WIRE_OPERATOR_START == (uint8_t)CRANE_CMD_START) &&
               (CRANE_WIRE_OPERATOR_RESET == (uint8_t)CRANE_CMD_RESET) &&
               (CRANE_WIRE_OPERATOR_STOP == (uint8_t)CRANE_CMD_STOP), "OperatorCommand.Kind");

/* The operator frame is event-triggered: every CRC-valid counter other than the last one is a new
 * command (the widest Profile 11 window, 14), and repeats never re-initialise the reference (255
 * saturates), so a repeated frame can never pass as a new command. */
#define OPERATOR_MAX_DELTA ((uint8_t)(CRANE_E2E_COUNTER_MODULO - 1U))
#define OPERATOR_MAX_NO_NEW_DATA ((uint8_t)255U)

static uint32_t required_mask(const crane_rt_machine_t *machine)
{
    uint32_t m = 0U;
    uint32_t a;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        if (machine->axis[a].required) {
            m |= (1U << a);
        }
    }
    return m;
}

int32_t crane_canmap_filters(const crane_rt_machine_t *machine, crane_can_filter_t *filters, uint32_t capacity,
                             uint32_t *count)
{
    int32_t st = CRANE_RT_OK;
    (void)machine; /* one filter set for every machine: the frames it does not use are counted */
    if ((filters == NULL) || (count == NULL)) {
        st = CRANE_RT_E_NULL;
    } else if (capacity < 4U) {
        st = CRANE_RT_E_CONFIG;
    } else {
        /* EMCY 0x081..0x087, TPDO1 0x181..0x187 (Command 0x181 is ours; filtered by decode),
         * TPDO2 0x281..0x287, heartbeats 0x700..0x77F: match the function code, any node. */
        filters[0].id = 0x080U;
        filters[0].mask = 0x7F8U;
        filters[1].id = 0x180U;
        filters[1].mask = 0x7F8U;
        filters[2].id = 0x280U;
        filters[2].mask = 0x7F8U;
        filters[3].id = 0x700U;
        filters[3].mask = 0x7F8U;
        *count = 4U;
    }
    return st;
}

int32_t crane_canmap_init(crane_canmap_t *map, crane_can_port_t *port, const crane_rt_machine_t *machine,
                          uint32_t heartbeat_cycles)
{
    int32_t st = CRANE_RT_OK;
    if ((map == NULL) || (port == NULL)) {
        st = CRANE_RT_E_NULL;
    } else if ((heartbeat_cycles < 1U) || (machine == NULL)) {
        st = CRANE_RT_E_CONFIG;
    } else {
        (void)memset(map, 0, sizeof(*map));
        map->port = port;
        map->machine = machine;
        map->heartbeat_cycles = heartbeat_cycles;
        map->sync_counter = 1U;
        const crane_e2e_config_t op_cfg = {OPERATOR_MAX_DELTA, OPERATOR_MAX_NO_NEW_DATA};
        if ((crane_tx_init(&map->tx) != CRANE_CAN_OK) || (crane_rx_init(&map->rx, NULL) != CRANE_CAN_OK) ||
            (crane_rx_init(&map->op_rx, &op_cfg) != CRANE_CAN_OK)) {
            st = CRANE_RT_E_IO;
        }
    }
    return st;
}

int32_t crane_canmap_set_operator_commands(crane_canmap_t *map, bool on)
{
    int32_t st = CRANE_RT_OK;
    if (map == NULL) {
        st = CRANE_RT_E_NULL;
    } else {
        map->operator_commands = on;
    }
    return st;
}

bool crane_canmap_merge_command(crane_operator_cmd_t *into, const crane_operator_cmd_t *other)
{
    bool dropped = false;
    if ((into != NULL) && (other != NULL) && (other->kind != CRANE_CMD_NONE)) {
        if (into->kind == CRANE_CMD_NONE) {
            *into = *other;
        } else if ((other->kind == CRANE_CMD_STOP) && (into->kind != CRANE_CMD_STOP)) {
            *into = *other; /* a stop is never the one dropped */
            dropped = true;
        } else {
            dropped = true;
        }
    }
    return dropped;
}

/* OperatorCommand 0x187: decoded with its own E2E state, merged into the scan's command. */
static void take_operator_command(crane_canmap_t *map, const crane_can_frame_t *f)
{
    if (!map->operator_commands) {
        map->counters.rx_ignored++;
        map->op.ignored_off++;
    } else {
        crane_operator_command_t v;
        const int32_t dc = crane_decode_operator_command(&map->op_rx, f, &v);
        if (dc == CRANE_CAN_OK) {
            crane_operator_cmd_t c;
            (void)memset(&c, 0, sizeof(c));
            if (v.kind == CRANE_OPERATOR_START) {
                c.kind = CRANE_CMD_START;
                c.x0 = v.x0;
                c.z0 = v.z0;
                c.end_point = (uint32_t)v.end_point;
            } else if (v.kind == CRANE_OPERATOR_RESET) {
                c.kind = CRANE_CMD_RESET;
            } else {
                c.kind = CRANE_CMD_STOP; /* the decoder admits only the DBC's Kind 1..3 */
            }
            map->counters.rx_frames++;
            map->op.taken++;
            if (crane_canmap_merge_command(&map->pending.cmd, &c)) {
                map->op.superseded++;
            }
        } else if (dc == CRANE_CAN_ERR_E2E_REPEATED) {
            map->counters.rx_ignored++;
            map->op.repeats++;
        } else {
            map->counters.rx_rejected++;
            if ((dc == CRANE_CAN_ERR_E2E_CRC) || (dc == CRANE_CAN_ERR_E2E_SEQUENCE)) {
                map->counters.e2e_errors++;
            }
            map->op.rejected++;
            map->op.last_reason = dc;
            map->op.last_signal = (dc == CRANE_CAN_ERR_RANGE) ? map->op_rx.bad_signal : NULL;
        }
    }
}

static int32_t axis_of_msg(crane_msg_t msg)
{
    int32_t a = -1;
    switch (msg) {
    case CRANE_MSG_TROLLEY_FEEDBACK:
    case CRANE_MSG_TROLLEY_STATUS:
    case CRANE_MSG_EMCY_TROLLEY:
    case CRANE_MSG_HEARTBEAT_TROLLEY:
        a = (int32_t)CRANE_AXIS_TROLLEY;
        break;
    case CRANE_MSG_SLEW_FEEDBACK:
    case CRANE_MSG_SLEW_STATUS:
    case CRANE_MSG_EMCY_SLEW:
    case CRANE_MSG_HEARTBEAT_SLEW:
        a = (int32_t)CRANE_AXIS_SLEW;
        break;
    case CRANE_MSG_LUFF_FEEDBACK:
    case CRANE_MSG_LUFF_STATUS:
    case CRANE_MSG_EMCY_LUFF:
    case CRANE_MSG_HEARTBEAT_LUFF:
        a = (int32_t)CRANE_AXIS_LUFF;
        break;
    case CRANE_MSG_HOIST_FEEDBACK:
    case CRANE_MSG_HOIST_STATUS:
    case CRANE_MSG_EMCY_HOIST:
    case CRANE_MSG_HEARTBEAT_HOIST:
        a = (int32_t)CRANE_AXIS_HOIST;
        break;
    case CRANE_MSG_ROPE_ANGLE:
    case CRANE_MSG_ROPE_LOAD:
    case CRANE_MSG_EMCY_ROPE_SENS:
    case CRANE_MSG_HEARTBEAT_ROPE_SENS:
        a = (int32_t)CRANE_AXIS_ROPESENS;
        break;
    default:
        a = -1;
        break;
    }
    return a;
}

/* Which feedback frames have arrived this cycle (valid or not). */
static void mark_arrived(crane_canmap_t *map, crane_msg_t msg)
{
    const int32_t a = axis_of_msg(msg);
    if ((a >= 0) && ((msg == CRANE_MSG_TROLLEY_FEEDBACK) || (msg == CRANE_MSG_SLEW_FEEDBACK) ||
                     (msg == CRANE_MSG_LUFF_FEEDBACK) || (msg == CRANE_MSG_HOIST_FEEDBACK) ||
                     (msg == CRANE_MSG_ROPE_ANGLE))) {
        map->arrived |= (1U << (uint32_t)a);
    }
}

static void accept(crane_canmap_t *map, const crane_decoded_t *d)
{
    const int32_t a = axis_of_msg(d->msg);
    crane_program_inputs_t *in = &map->pending;
    if (a < 0) {
        map->counters.rx_ignored++;
    } else if (!map->machine->axis[a].required) {
        map->counters.rx_ignored++;
    } else {
        switch (d->msg) {
        case CRANE_MSG_TROLLEY_FEEDBACK:
        case CRANE_MSG_SLEW_FEEDBACK:
        case CRANE_MSG_LUFF_FEEDBACK:
        case CRANE_MSG_HOIST_FEEDBACK:
            in->axis[a].valid = true;
            in->axis[a].position = d->axis_feedback.position;
            in->axis[a].velocity = d->axis_feedback.velocity;
            break;
        case CRANE_MSG_ROPE_ANGLE:
            in->axis[a].valid = true;
            in->axis[a].position = d->rope_angle.angle_x_rad;
            in->axis[a].velocity = 0.0;
            in->rope_angle_valid = d->rope_angle.valid;
            break;
        case CRANE_MSG_ROPE_LOAD:
            /* the load cell: not part of the feedback set (a machine without one runs as before);
             * the rope sensor sends it before RopeAngle, so a lock-step scan has it when the set is
             * complete. Whether it is required is the program's (load.h). */
            in->load_valid = d->rope_load.valid;
            in->load_force = d->rope_load.force_n;
            map->load_seen = true;
            map->load_arrived = true;
            break;
        case CRANE_MSG_TROLLEY_STATUS:
        case CRANE_MSG_SLEW_STATUS:
        case CRANE_MSG_LUFF_STATUS:
        case CRANE_MSG_HOIST_STATUS:
            in->node[a].received = true;
            in->node[a].status_word = d->drive_status.status_word;
            in->node[a].error_code = d->drive_status.error_code;
            break;
        case CRANE_MSG_EMCY_TROLLEY:
        case CRANE_MSG_EMCY_SLEW:
        case CRANE_MSG_EMCY_LUFF:
        case CRANE_MSG_EMCY_HOIST:
        case CRANE_MSG_EMCY_ROPE_SENS:
            if (d->emcy.error_code != 0U) {
                in->node[a].emcy = true;
            }
            map->emcy_code[a] = d->emcy.error_code;
            break;
        default:
            /* heartbeats */
            in->node[a].heartbeat = true;
            in->node[a].nmt_state = d->nmt_state;
            if (d->nmt_state == NMT_BOOTUP) {
                map->bootups |= (1U << (uint32_t)a);
            }
            break;
        }
    }
}

/* Freshness (cranecan/codec.h): a feedback frame must answer one of the last SYNCs sent, so a
 * replayed run of old frames, whose alive counters are in sequence among themselves, is rejected.
 * Before the first SYNC there is nothing to answer (a free-running node's first frames). */
static bool fresh(const crane_canmap_t *map, const crane_can_frame_t *f, crane_msg_t msg)
{
    bool ok = true;
    const crane_msg_info_t *info = crane_catalogue_info(msg);
    if ((map->cycle > 0U) && (info != NULL) && info->freshness) {
        const uint8_t last_sync = (map->sync_counter <= 1U) ? SYNC_COUNTER_MAX : (uint8_t)(map->sync_counter - 1U);
        uint8_t age = 0U;
        ok = (crane_freshness_age(f, last_sync, &age) == CRANE_CAN_OK) && (age <= CRANE_FRESHNESS_WINDOW);
    }
    return ok;
}

int32_t crane_canmap_drain(crane_canmap_t *map)
{
    int32_t st = CRANE_RT_OK;
    if (map == NULL) {
        st = CRANE_RT_E_NULL;
    } else {
        bool more = true;
        uint32_t budget = 256U;
        while (more && (budget > 0U)) {
            crane_can_frame_t f;
            crane_decoded_t d;
            const int32_t rc = crane_can_port_receive(map->port, &f, NULL);
            budget--;
            if (rc == CRANE_CAN_ERR_AGAIN) {
                more = false;
            } else if (rc != CRANE_CAN_OK) {
                st = CRANE_RT_E_IO;
                more = false;
            } else if ((f.id == crane_catalogue[CRANE_MSG_OPERATOR_COMMAND].id) && !f.extended) {
                take_operator_command(map, &f);
            } else if (map->cia402 && crane_canmap_take_cia402(map, &f)) {
                /* a drive PDO of the cia402 profile */
            } else {
                const int32_t dc = crane_decode_any(&map->rx, &f, &d);
                crane_msg_t msg = CRANE_MSG_COUNT;
                if (crane_catalogue_find(f.id, &msg) == CRANE_CAN_OK) {
                    mark_arrived(map, msg);
                }
                if ((dc == CRANE_CAN_OK) && !fresh(map, &f, d.msg)) {
                    map->counters.rx_rejected++;
                    map->counters.e2e_errors++;
                    map->counters.stale++;
                } else if (dc == CRANE_CAN_OK) {
                    map->counters.rx_frames++;
                    accept(map, &d);
                } else {
                    map->counters.rx_rejected++;
                    if ((dc == CRANE_CAN_ERR_E2E_CRC) || (dc == CRANE_CAN_ERR_E2E_REPEATED) ||
                        (dc == CRANE_CAN_ERR_E2E_SEQUENCE)) {
                        map->counters.e2e_errors++;
                    }
                }
            }
        }
    }
    return st;
}

bool crane_canmap_feedback_complete(const crane_canmap_t *map)
{
    bool done = false;
    if (map != NULL) {
        const uint32_t req = required_mask(map->machine);
        done = ((map->arrived & req) == req);
    }
    return done;
}

static crane_msg_t feedback_msg(crane_axis_t a)
{
    static const crane_msg_t MSGS[CRANE_AXIS_COUNT] = {
        CRANE_MSG_TROLLEY_FEEDBACK, CRANE_MSG_SLEW_FEEDBACK, CRANE_MSG_LUFF_FEEDBACK,
        CRANE_MSG_HOIST_FEEDBACK, CRANE_MSG_ROPE_ANGLE};
    return MSGS[a];
}

int32_t crane_canmap_take_inputs(crane_canmap_t *map, crane_program_inputs_t *inputs)
{
    int32_t st = CRANE_RT_OK;
    if ((map == NULL) || (inputs == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        uint32_t a;
        crane_can_state_t cs = CRANE_CAN_STATE_ERROR_ACTIVE;
        for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            if (map->machine->axis[a].required && !map->pending.axis[a].valid) {
                map->counters.missing++;
                if (((map->arrived & (1U << a)) == 0U) && !(map->cia402 && map->machine->axis[a].drive)) {
                    /* E2E bookkeeping of a cycle without a frame (cranecan/codec.h) */
                    (void)crane_rx_no_new_data(&map->rx, feedback_msg((crane_axis_t)a));
                }
            }
        }
        if (map->load_seen && !map->load_arrived) {
            (void)crane_rx_no_new_data(&map->rx, CRANE_MSG_ROPE_LOAD); /* once it has been seen */
        }
        map->load_arrived = false;
        for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            if ((map->bootups & (1U << a)) != 0U) {
                map->pending.node[a].heartbeat = true;
                map->pending.node[a].nmt_state = NMT_BOOTUP; /* a reboot is not hidden by a later heartbeat */
            }
        }
        for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            map->pending.node[a].cia402_timeout = map->cia402 && map->machine->axis[a].drive && map->drive[a].timed_out;
        }
        map->bootups_taken = map->bootups;
        map->bootups = 0U;
        if (crane_can_port_state(map->port, &cs) == CRANE_CAN_OK) {
            map->pending.bus_off = (cs == CRANE_CAN_STATE_BUS_OFF);
        }
        *inputs = map->pending;
        (void)memset(&map->pending, 0, sizeof(map->pending));
        map->arrived = 0U;
    }
    return st;
}

/* The setpoint frame of one drive axis: the bus assigns each axis its message (can/crane.dbc). */
static void send_setpoint(crane_canmap_t *map, crane_axis_t axis, const crane_program_outputs_t *out)
{
    crane_can_frame_t f;
    if (axis == CRANE_AXIS_TROLLEY) {
        crane_trolley_setpoint_t ts;
        ts.force_n = out->effort[CRANE_AXIS_TROLLEY];
        crane_canmap_count_send(map, crane_encode_trolley_setpoint(&map->tx, &ts, &f), &f);
    } else if ((axis == CRANE_AXIS_SLEW) || (axis == CRANE_AXIS_LUFF)) {
        crane_torque_setpoint_t ms;
        ms.torque_nm = out->effort[axis];
        crane_canmap_count_send(map, crane_encode_torque_setpoint(&map->tx, (axis == CRANE_AXIS_SLEW) ? CRANE_MSG_SLEW_SETPOINT
                                                                                 : CRANE_MSG_LUFF_SETPOINT, &ms, &f), &f);
    } else if (axis == CRANE_AXIS_HOIST) {
        crane_hoist_setpoint_t hs;
        hs.mode = out->hoist_mode;
        hs.length_m = out->hoist_length;
        hs.speed_mps = out->hoist_speed;
        crane_canmap_count_send(map, crane_encode_hoist_setpoint(&map->tx, &hs, &f), &f);
    } else {
        /* the rope sensor takes no setpoint */
    }
}

int32_t crane_canmap_send_emcy(crane_canmap_t *map, const crane_emcy_t *emcy)
{
    int32_t st = CRANE_RT_OK;
    if ((map == NULL) || (emcy == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        crane_can_frame_t f;
        const uint64_t tx_errors = map->counters.tx_errors;
        crane_canmap_count_send(map, crane_encode_emcy(CRANE_MSG_EMCY_CTRL, emcy, &f), &f);
        if (map->counters.tx_errors != tx_errors) {
            st = CRANE_RT_E_IO;
        }
    }
    return st;
}

int32_t crane_canmap_write(crane_canmap_t *map, const crane_program_outputs_t *out)
{
    int32_t st = CRANE_RT_OK;
    if ((map == NULL) || (out == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        crane_can_frame_t f;
        crane_command_t cmd;
        const uint64_t tx_errors = map->counters.tx_errors;
        uint32_t a;
        cmd.mode = out->mode;
        cmd.enable = out->enable;
        cmd.fault_reset = out->fault_reset;
        cmd.brake_release = out->brake_release;
        cmd.phase = out->phase;
        cmd.tick = out->tick;
        if (!map->cia402) {
            crane_canmap_count_send(map, crane_encode_command(&map->tx, &cmd, &f), &f); /* cia402: each drive's controlword */
        }
        for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            if (map->machine->axis[a].drive) {
                if (map->cia402) {
                    crane_canmap_send_cia402(map, (crane_axis_t)a, out);
                } else {
                    send_setpoint(map, (crane_axis_t)a, out);
                }
            }
        }
        if ((map->cycle % (uint64_t)map->heartbeat_cycles) == 0U) {
            crane_canmap_count_send(map, crane_encode_heartbeat(CRANE_MSG_HEARTBEAT_CTRL, NMT_OPERATIONAL, &f), &f);
        }
        crane_canmap_count_send(map, crane_encode_sync(map->sync_counter, &f), &f);
        map->sync_counter = (map->sync_counter >= SYNC_COUNTER_MAX) ? 1U : (uint8_t)(map->sync_counter + 1U);
        map->cycle++;
        if (map->counters.tx_errors != tx_errors) {
            st = CRANE_RT_E_IO;
        }
    }
    return st;
}
