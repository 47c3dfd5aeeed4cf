/* Codec: physical values <-> frames (see cranecan/codec.h).
 *
 * Signal placement, scaling, rounding and DBC ranges all come from the
 * cantools-generated crane_dbc.[ch] (built from can/crane.dbc with --use-round,
 * so encoding rounds to the nearest step instead of truncating, which would bias
 * every setpoint by up to one LSB towards zero). This file only sequences:
 * validate -> pack/unpack (generated) -> E2E -> count. */
#include <string.h>

#include "crane_dbc.h"
#include "cranecan/codec.h"

#define DEFAULT_MAX_DELTA        (2U)
#define DEFAULT_MAX_NO_NEW_DATA  (10U)

int32_t crane_tx_init(crane_tx_t *tx)
{
    if (tx == NULL) {
        return CRANE_CAN_ERR_NULL;
    }
    for (uint32_t i = 0U; i < (uint32_t)CRANE_MSG_COUNT; i++) {
        (void)crane_e2e_tx_init(&tx->e2e[i]);
    }
    tx->bad_signal = NULL;
    return CRANE_CAN_OK;
}

int32_t crane_rx_init(crane_rx_t *rx, const crane_e2e_config_t *cfg)
{
    if (rx == NULL) {
        return CRANE_CAN_ERR_NULL;
    }
    crane_e2e_config_t c = { DEFAULT_MAX_DELTA, DEFAULT_MAX_NO_NEW_DATA };
    if (cfg != NULL) {
        if ((cfg->max_delta < 1U) || (cfg->max_delta >= CRANE_E2E_COUNTER_MODULO)) {
            return CRANE_CAN_ERR_ARG;
        }
        c = *cfg;
    }
    rx->cfg = c;
    for (uint32_t i = 0U; i < (uint32_t)CRANE_MSG_COUNT; i++) {
        (void)crane_e2e_rx_init(&rx->e2e[i]);
    }
    (void)memset(&rx->counters, 0, sizeof(rx->counters));
    rx->last_e2e = CRANE_E2E_NO_NEW_DATA;
    rx->bad_signal = NULL;
    return CRANE_CAN_OK;
}

/* ---- transmit helpers ----------------------------------------------------------- */

static int32_t tx_range_error(crane_tx_t *tx, const char *signal)
{
    tx->bad_signal = signal;
    return CRANE_CAN_ERR_RANGE;
}

/* Completes a packed payload: identifier, DLC and, for protected messages, the
 * alive counter and CRC. pack_rc is the generated pack function's result. */
static int32_t tx_finish(crane_tx_t *tx, crane_msg_t msg, int pack_rc, const uint8_t *buf,
                         crane_can_frame_t *out)
{
    const crane_msg_info_t *info = &crane_catalogue[msg];
    if (pack_rc != (int)info->dlc) {
        return CRANE_CAN_ERR_ARG; /* unreachable with a consistent DBC */
    }
    crane_can_frame_t f;
    (void)memset(&f, 0, sizeof(f));
    f.id = info->id;
    f.dlc = info->dlc;
    (void)memcpy(f.data, buf, info->dlc);
    if (info->e2e) {
        if (tx == NULL) {
            return CRANE_CAN_ERR_NULL;
        }
        (void)crane_e2e_protect(&tx->e2e[msg], info->data_id, f.data, f.dlc);
        tx->bad_signal = NULL;
    }
    *out = f;
    return CRANE_CAN_OK;
}

int32_t crane_encode_command(crane_tx_t *tx, const crane_command_t *v, crane_can_frame_t *out)
{
    if ((tx == NULL) || (v == NULL) || (out == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    struct crane_dbc_command_t m;
    (void)crane_dbc_command_init(&m);
    if (!crane_dbc_command_mode_is_in_range(v->mode)) {
        return tx_range_error(tx, "Command.Mode");
    }
    m.mode = v->mode;
    m.enable = v->enable ? 1U : 0U;
    m.fault_reset = v->fault_reset ? 1U : 0U;
    m.brake_release = v->brake_release ? 1U : 0U;
    m.phase = v->phase;
    m.tick = v->tick;
    uint8_t buf[CRANE_CAN_MAX_DLC] = { 0 };
    return tx_finish(tx, CRANE_MSG_COMMAND, crane_dbc_command_pack(buf, &m, sizeof(buf)), buf, out);
}

int32_t crane_encode_trolley_setpoint(crane_tx_t *tx, const crane_trolley_setpoint_t *v,
                                      crane_can_frame_t *out)
{
    if ((tx == NULL) || (v == NULL) || (out == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    /* Phys-range checks reject NaN and infinities too (every comparison is false). */
    if (!crane_dbc_trolley_setpoint_force_is_in_phys_range(v->force_n)) {
        return tx_range_error(tx, "TrolleySetpoint.Force");
    }
    struct crane_dbc_trolley_setpoint_t m;
    (void)crane_dbc_trolley_setpoint_init(&m);
    m.force = crane_dbc_trolley_setpoint_force_encode(v->force_n);
    uint8_t buf[CRANE_CAN_MAX_DLC] = { 0 };
    return tx_finish(tx, CRANE_MSG_TROLLEY_SETPOINT, crane_dbc_trolley_setpoint_pack(buf, &m, sizeof(buf)),
                     buf, out);
}

int32_t crane_encode_torque_setpoint(crane_tx_t *tx, crane_msg_t msg, const crane_torque_setpoint_t *v,
                                     crane_can_frame_t *out)
{
    if ((tx == NULL) || (v == NULL) || (out == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    uint8_t buf[CRANE_CAN_MAX_DLC] = { 0 };
    int pack_rc;
    if (msg == CRANE_MSG_SLEW_SETPOINT) {
        if (!crane_dbc_slew_setpoint_torque_is_in_phys_range(v->torque_nm)) {
            return tx_range_error(tx, "SlewSetpoint.Torque");
        }
        struct crane_dbc_slew_setpoint_t m;
        (void)crane_dbc_slew_setpoint_init(&m);
        m.torque = crane_dbc_slew_setpoint_torque_encode(v->torque_nm);
        pack_rc = crane_dbc_slew_setpoint_pack(buf, &m, sizeof(buf));
    } else if (msg == CRANE_MSG_LUFF_SETPOINT) {
        if (!crane_dbc_luff_setpoint_torque_is_in_phys_range(v->torque_nm)) {
            return tx_range_error(tx, "LuffSetpoint.Torque");
        }
        struct crane_dbc_luff_setpoint_t m;
        (void)crane_dbc_luff_setpoint_init(&m);
        m.torque = crane_dbc_luff_setpoint_torque_encode(v->torque_nm);
        pack_rc = crane_dbc_luff_setpoint_pack(buf, &m, sizeof(buf));
    } else {
        return CRANE_CAN_ERR_WRONG_MESSAGE;
    }
    return tx_finish(tx, msg, pack_rc, buf, out);
}

int32_t crane_encode_hoist_setpoint(crane_tx_t *tx, const crane_hoist_setpoint_t *v, crane_can_frame_t *out)
{
    if ((tx == NULL) || (v == NULL) || (out == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    if (!crane_dbc_hoist_setpoint_mode_is_in_range(v->mode)) {
        return tx_range_error(tx, "HoistSetpoint.Mode");
    }
    if (!crane_dbc_hoist_setpoint_length_is_in_phys_range(v->length_m)) {
        return tx_range_error(tx, "HoistSetpoint.Length");
    }
    if (!crane_dbc_hoist_setpoint_speed_is_in_phys_range(v->speed_mps)) {
        return tx_range_error(tx, "HoistSetpoint.Speed");
    }
    struct crane_dbc_hoist_setpoint_t m;
    (void)crane_dbc_hoist_setpoint_init(&m);
    m.mode = v->mode;
    m.length = crane_dbc_hoist_setpoint_length_encode(v->length_m);
    m.speed = crane_dbc_hoist_setpoint_speed_encode(v->speed_mps);
    uint8_t buf[CRANE_CAN_MAX_DLC] = { 0 };
    return tx_finish(tx, CRANE_MSG_HOIST_SETPOINT, crane_dbc_hoist_setpoint_pack(buf, &m, sizeof(buf)), buf,
                     out);
}

int32_t crane_encode_axis_feedback(crane_tx_t *tx, crane_msg_t msg, const crane_axis_feedback_t *v,
                                   crane_can_frame_t *out)
{
    if ((tx == NULL) || (v == NULL) || (out == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    uint8_t buf[CRANE_CAN_MAX_DLC] = { 0 };
    int pack_rc;
    switch (msg) {
    case CRANE_MSG_TROLLEY_FEEDBACK: {
        if (!crane_dbc_trolley_feedback_position_is_in_phys_range(v->position)) {
            return tx_range_error(tx, "TrolleyFeedback.Position");
        }
        if (!crane_dbc_trolley_feedback_velocity_is_in_phys_range(v->velocity)) {
            return tx_range_error(tx, "TrolleyFeedback.Velocity");
        }
        struct crane_dbc_trolley_feedback_t m;
        (void)crane_dbc_trolley_feedback_init(&m);
        m.position = crane_dbc_trolley_feedback_position_encode(v->position);
        m.velocity = crane_dbc_trolley_feedback_velocity_encode(v->velocity);
        pack_rc = crane_dbc_trolley_feedback_pack(buf, &m, sizeof(buf));
        break;
    }
    case CRANE_MSG_SLEW_FEEDBACK: {
        if (!crane_dbc_slew_feedback_angle_is_in_phys_range(v->position)) {
            return tx_range_error(tx, "SlewFeedback.Angle");
        }
        if (!crane_dbc_slew_feedback_rate_is_in_phys_range(v->velocity)) {
            return tx_range_error(tx, "SlewFeedback.Rate");
        }
        struct crane_dbc_slew_feedback_t m;
        (void)crane_dbc_slew_feedback_init(&m);
        m.angle = crane_dbc_slew_feedback_angle_encode(v->position);
        m.rate = crane_dbc_slew_feedback_rate_encode(v->velocity);
        pack_rc = crane_dbc_slew_feedback_pack(buf, &m, sizeof(buf));
        break;
    }
    case CRANE_MSG_LUFF_FEEDBACK: {
        if (!crane_dbc_luff_feedback_angle_is_in_phys_range(v->position)) {
            return tx_range_error(tx, "LuffFeedback.Angle");
        }
        if (!crane_dbc_luff_feedback_rate_is_in_phys_range(v->velocity)) {
            return tx_range_error(tx, "LuffFeedback.Rate");
        }
        struct crane_dbc_luff_feedback_t m;
        (void)crane_dbc_luff_feedback_init(&m);
        m.angle = crane_dbc_luff_feedback_angle_encode(v->position);
        m.rate = crane_dbc_luff_feedback_rate_encode(v->velocity);
        pack_rc = crane_dbc_luff_feedback_pack(buf, &m, sizeof(buf));
        break;
    }
    case CRANE_MSG_HOIST_FEEDBACK: {
        if (!crane_dbc_hoist_feedback_length_is_in_phys_range(v->position)) {
            return tx_range_error(tx, "HoistFeedback.Length");
        }
        if (!crane_dbc_hoist_feedback_speed_is_in_phys_range(v->velocity)) {
            return tx_range_error(tx, "HoistFeedback.Speed");
        }
        struct crane_dbc_hoist_feedback_t m;
        (void)crane_dbc_hoist_feedback_init(&m);
        m.length = crane_dbc_hoist_feedback_length_encode(v->position);
        m.speed = crane_dbc_hoist_feedback_speed_encode(v->velocity);
        pack_rc = crane_dbc_hoist_feedback_pack(buf, &m, sizeof(buf));
        break;
    }
    default:
        return CRANE_CAN_ERR_WRONG_MESSAGE;
    }
    return tx_finish(tx, msg, pack_rc, buf, out);
}

int32_t crane_encode_rope_angle(crane_tx_t *tx, const crane_rope_angle_t *v, crane_can_frame_t *out)
{
    if ((tx == NULL) || (v == NULL) || (out == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    if (!crane_dbc_rope_angle_angle_x_is_in_phys_range(v->angle_x_rad)) {
        return tx_range_error(tx, "RopeAngle.AngleX");
    }
    if (!crane_dbc_rope_angle_angle_y_is_in_phys_range(v->angle_y_rad)) {
        return tx_range_error(tx, "RopeAngle.AngleY");
    }
    struct crane_dbc_rope_angle_t m;
    (void)crane_dbc_rope_angle_init(&m);
    m.valid = v->valid ? 1U : 0U;
    m.angle_x = crane_dbc_rope_angle_angle_x_encode(v->angle_x_rad);
    m.angle_y = crane_dbc_rope_angle_angle_y_encode(v->angle_y_rad);
    uint8_t buf[CRANE_CAN_MAX_DLC] = { 0 };
    return tx_finish(tx, CRANE_MSG_ROPE_ANGLE, crane_dbc_rope_angle_pack(buf, &m, sizeof(buf)), buf, out);
}

/* The four drive status messages share one layout; the generated struct of each
 * is still used so that a DBC change to one of them is not silently ignored. */
int32_t crane_encode_drive_status(crane_tx_t *tx, crane_msg_t msg, const crane_drive_status_t *v,
                                  crane_can_frame_t *out)
{
    if ((tx == NULL) || (v == NULL) || (out == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    uint8_t buf[CRANE_CAN_MAX_DLC] = { 0 };
    int pack_rc;
    switch (msg) {
    case CRANE_MSG_TROLLEY_STATUS: {
        struct crane_dbc_trolley_status_t m;
        (void)crane_dbc_trolley_status_init(&m);
        m.status_word = v->status_word;
        m.mode_display = v->mode_display;
        m.error_code = v->error_code;
        pack_rc = crane_dbc_trolley_status_pack(buf, &m, sizeof(buf));
        break;
    }
    case CRANE_MSG_SLEW_STATUS: {
        struct crane_dbc_slew_status_t m;
        (void)crane_dbc_slew_status_init(&m);
        m.status_word = v->status_word;
        m.mode_display = v->mode_display;
        m.error_code = v->error_code;
        pack_rc = crane_dbc_slew_status_pack(buf, &m, sizeof(buf));
        break;
    }
    case CRANE_MSG_LUFF_STATUS: {
        struct crane_dbc_luff_status_t m;
        (void)crane_dbc_luff_status_init(&m);
        m.status_word = v->status_word;
        m.mode_display = v->mode_display;
        m.error_code = v->error_code;
        pack_rc = crane_dbc_luff_status_pack(buf, &m, sizeof(buf));
        break;
    }
    case CRANE_MSG_HOIST_STATUS: {
        struct crane_dbc_hoist_status_t m;
        (void)crane_dbc_hoist_status_init(&m);
        m.status_word = v->status_word;
        m.mode_display = v->mode_display;
        m.error_code = v->error_code;
        pack_rc = crane_dbc_hoist_status_pack(buf, &m, sizeof(buf));
        break;
    }
    default:
        return CRANE_CAN_ERR_WRONG_MESSAGE;
    }
    return tx_finish(tx, msg, pack_rc, buf, out);
}

int32_t crane_encode_sync(uint8_t counter, crane_can_frame_t *out)
{
    if (out == NULL) {
        return CRANE_CAN_ERR_NULL;
    }
    if (!crane_dbc_sync_sync_counter_is_in_range(counter)) {
        return CRANE_CAN_ERR_RANGE;
    }
    struct crane_dbc_sync_t m;
    (void)crane_dbc_sync_init(&m);
    m.sync_counter = counter;
    uint8_t buf[CRANE_CAN_MAX_DLC] = { 0 };
    return tx_finish(NULL, CRANE_MSG_SYNC, crane_dbc_sync_pack(buf, &m, sizeof(buf)), buf, out);
}

/* Heartbeat and EMCY of all six nodes have identical layouts (CiA 301); the
 * controller's generated pack is used for all, and the identifier comes from the
 * catalogue. tests/can/test_codec.c checks that the DBC layouts are identical. */
static bool is_heartbeat(crane_msg_t msg)
{
    return (msg >= CRANE_MSG_HEARTBEAT_CTRL) && (msg <= CRANE_MSG_HEARTBEAT_ROPE_SENS);
}

static bool is_emcy(crane_msg_t msg)
{
    return (msg >= CRANE_MSG_EMCY_CTRL) && (msg <= CRANE_MSG_EMCY_ROPE_SENS);
}

int32_t crane_encode_heartbeat(crane_msg_t msg, uint8_t nmt_state, crane_can_frame_t *out)
{
    if (out == NULL) {
        return CRANE_CAN_ERR_NULL;
    }
    if (!is_heartbeat(msg)) {
        return CRANE_CAN_ERR_WRONG_MESSAGE;
    }
    if (!crane_dbc_heartbeat_ctrl_nmt_state_is_in_range(nmt_state)) {
        return CRANE_CAN_ERR_RANGE;
    }
    struct crane_dbc_heartbeat_ctrl_t m;
    (void)crane_dbc_heartbeat_ctrl_init(&m);
    m.nmt_state = nmt_state;
    uint8_t buf[CRANE_CAN_MAX_DLC] = { 0 };
    return tx_finish(NULL, msg, crane_dbc_heartbeat_ctrl_pack(buf, &m, sizeof(buf)), buf, out);
}

int32_t crane_encode_emcy(crane_msg_t msg, const crane_emcy_t *v, crane_can_frame_t *out)
{
    if ((v == NULL) || (out == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    if (!is_emcy(msg)) {
        return CRANE_CAN_ERR_WRONG_MESSAGE;
    }
    if (!crane_dbc_emcy_ctrl_detail_is_in_range(v->detail)) {
        return CRANE_CAN_ERR_RANGE;
    }
    struct crane_dbc_emcy_ctrl_t m;
    (void)crane_dbc_emcy_ctrl_init(&m);
    m.error_code = v->error_code;
    m.error_register = v->error_register;
    m.crane_fault = v->crane_fault;
    m.detail = v->detail;
    uint8_t buf[CRANE_CAN_MAX_DLC] = { 0 };
    return tx_finish(NULL, msg, crane_dbc_emcy_ctrl_pack(buf, &m, sizeof(buf)), buf, out);
}

/* ---- receive helpers ------------------------------------------------------------ */

static int32_t rx_reject(crane_rx_t *rx, int32_t reason)
{
    crane_rx_counters_t *c = &rx->counters;
    switch (reason) {
    case CRANE_CAN_ERR_UNKNOWN_ID: c->unknown_id++; break;
    case CRANE_CAN_ERR_FORMAT: c->wrong_format++; break;
    case CRANE_CAN_ERR_DLC: c->wrong_dlc++; break;
    case CRANE_CAN_ERR_E2E_CRC: c->wrong_crc++; break;
    case CRANE_CAN_ERR_E2E_REPEATED: c->repeated++; break;
    case CRANE_CAN_ERR_E2E_SEQUENCE: c->wrong_sequence++; break;
    case CRANE_CAN_ERR_RANGE: c->out_of_range++; break;
    case CRANE_CAN_ERR_WRONG_MESSAGE: c->wrong_message++; break;
    default: break; /* no other reasons reach here */
    }
    return reason;
}

static int32_t rx_range_error(crane_rx_t *rx, const char *signal)
{
    rx->bad_signal = signal;
    return rx_reject(rx, CRANE_CAN_ERR_RANGE);
}

static int32_t rx_accept(crane_rx_t *rx)
{
    rx->counters.accepted++;
    rx->bad_signal = NULL;
    return CRANE_CAN_OK;
}

/* Everything a frame must pass before its signals are looked at: format,
 * identifier, the decoder's message set [first, last], DLC, E2E. */
static int32_t rx_precheck(crane_rx_t *rx, const crane_can_frame_t *f, crane_msg_t first, crane_msg_t last,
                           crane_msg_t *msg)
{
    if (f->extended || f->remote) {
        return rx_reject(rx, CRANE_CAN_ERR_FORMAT);
    }
    crane_msg_t m = CRANE_MSG_COUNT;
    if (crane_catalogue_find(f->id, &m) != CRANE_CAN_OK) {
        return rx_reject(rx, CRANE_CAN_ERR_UNKNOWN_ID);
    }
    if ((m < first) || (m > last)) {
        return rx_reject(rx, CRANE_CAN_ERR_WRONG_MESSAGE);
    }
    *msg = m;
    const crane_msg_info_t *info = &crane_catalogue[m];
    if (f->dlc != info->dlc) {
        return rx_reject(rx, CRANE_CAN_ERR_DLC);
    }
    if (info->e2e) {
        crane_e2e_status_t st = CRANE_E2E_NO_NEW_DATA;
        (void)crane_e2e_check(&rx->e2e[m], &rx->cfg, info->data_id, f->data, f->dlc, &st);
        rx->last_e2e = st;
        int32_t rc = CRANE_CAN_OK;
        switch (st) {
        case CRANE_E2E_OK: rx->counters.lost += rx->e2e[m].lost; break;
        case CRANE_E2E_WRONG_CRC: rc = rx_reject(rx, CRANE_CAN_ERR_E2E_CRC); break;
        case CRANE_E2E_REPEATED: rc = rx_reject(rx, CRANE_CAN_ERR_E2E_REPEATED); break;
        default: rc = rx_reject(rx, CRANE_CAN_ERR_E2E_SEQUENCE); break;
        }
        if (rc != CRANE_CAN_OK) {
            return rc;
        }
    }
    return CRANE_CAN_OK;
}

int32_t crane_decode_command(crane_rx_t *rx, const crane_can_frame_t *f, crane_command_t *v)
{
    if ((rx == NULL) || (f == NULL) || (v == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    crane_msg_t msg = CRANE_MSG_COUNT;
    int32_t rc = rx_precheck(rx, f, CRANE_MSG_COMMAND, CRANE_MSG_COMMAND, &msg);
    if (rc != CRANE_CAN_OK) {
        return rc;
    }
    struct crane_dbc_command_t m;
    (void)crane_dbc_command_unpack(&m, f->data, f->dlc);
    if (!crane_dbc_command_mode_is_in_range(m.mode)) {
        return rx_range_error(rx, "Command.Mode");
    }
    v->mode = m.mode;
    v->enable = (m.enable != 0U);
    v->fault_reset = (m.fault_reset != 0U);
    v->brake_release = (m.brake_release != 0U);
    v->phase = m.phase;
    v->tick = m.tick;
    return rx_accept(rx);
}

int32_t crane_decode_trolley_setpoint(crane_rx_t *rx, const crane_can_frame_t *f,
                                      crane_trolley_setpoint_t *v)
{
    if ((rx == NULL) || (f == NULL) || (v == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    crane_msg_t msg = CRANE_MSG_COUNT;
    int32_t rc = rx_precheck(rx, f, CRANE_MSG_TROLLEY_SETPOINT, CRANE_MSG_TROLLEY_SETPOINT, &msg);
    if (rc != CRANE_CAN_OK) {
        return rc;
    }
    struct crane_dbc_trolley_setpoint_t m;
    (void)crane_dbc_trolley_setpoint_unpack(&m, f->data, f->dlc);
    if (!crane_dbc_trolley_setpoint_force_is_in_range(m.force)) {
        return rx_range_error(rx, "TrolleySetpoint.Force");
    }
    v->force_n = crane_dbc_trolley_setpoint_force_decode(m.force);
    return rx_accept(rx);
}

int32_t crane_decode_torque_setpoint(crane_rx_t *rx, const crane_can_frame_t *f, crane_msg_t *msg,
                                     crane_torque_setpoint_t *v)
{
    if ((rx == NULL) || (f == NULL) || (v == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    crane_msg_t m_id = CRANE_MSG_COUNT;
    int32_t rc = rx_precheck(rx, f, CRANE_MSG_SLEW_SETPOINT, CRANE_MSG_LUFF_SETPOINT, &m_id);
    if (rc != CRANE_CAN_OK) {
        return rc;
    }
    double torque;
    if (m_id == CRANE_MSG_SLEW_SETPOINT) {
        struct crane_dbc_slew_setpoint_t m;
        (void)crane_dbc_slew_setpoint_unpack(&m, f->data, f->dlc);
        if (!crane_dbc_slew_setpoint_torque_is_in_range(m.torque)) {
            return rx_range_error(rx, "SlewSetpoint.Torque");
        }
        torque = crane_dbc_slew_setpoint_torque_decode(m.torque);
    } else {
        struct crane_dbc_luff_setpoint_t m;
        (void)crane_dbc_luff_setpoint_unpack(&m, f->data, f->dlc);
        if (!crane_dbc_luff_setpoint_torque_is_in_range(m.torque)) {
            return rx_range_error(rx, "LuffSetpoint.Torque");
        }
        torque = crane_dbc_luff_setpoint_torque_decode(m.torque);
    }
    v->torque_nm = torque;
    if (msg != NULL) {
        *msg = m_id;
    }
    return rx_accept(rx);
}

int32_t crane_decode_hoist_setpoint(crane_rx_t *rx, const crane_can_frame_t *f, crane_hoist_setpoint_t *v)
{
    if ((rx == NULL) || (f == NULL) || (v == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    crane_msg_t msg = CRANE_MSG_COUNT;
    int32_t rc = rx_precheck(rx, f, CRANE_MSG_HOIST_SETPOINT, CRANE_MSG_HOIST_SETPOINT, &msg);
    if (rc != CRANE_CAN_OK) {
        return rc;
    }
    struct crane_dbc_hoist_setpoint_t m;
    (void)crane_dbc_hoist_setpoint_unpack(&m, f->data, f->dlc);
    if (!crane_dbc_hoist_setpoint_mode_is_in_range(m.mode)) {
        return rx_range_error(rx, "HoistSetpoint.Mode");
    }
    if (!crane_dbc_hoist_setpoint_length_is_in_range(m.length)) {
        return rx_range_error(rx, "HoistSetpoint.Length");
    }
    if (!crane_dbc_hoist_setpoint_speed_is_in_range(m.speed)) {
        return rx_range_error(rx, "HoistSetpoint.Speed");
    }
    v->mode = m.mode;
    v->length_m = crane_dbc_hoist_setpoint_length_decode(m.length);
    v->speed_mps = crane_dbc_hoist_setpoint_speed_decode(m.speed);
    return rx_accept(rx);
}

int32_t crane_decode_axis_feedback(crane_rx_t *rx, const crane_can_frame_t *f, crane_msg_t *msg,
                                   crane_axis_feedback_t *v)
{
    if ((rx == NULL) || (f == NULL) || (v == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    crane_msg_t m_id = CRANE_MSG_COUNT;
    int32_t rc = rx_precheck(rx, f, CRANE_MSG_TROLLEY_FEEDBACK, CRANE_MSG_HOIST_FEEDBACK, &m_id);
    if (rc != CRANE_CAN_OK) {
        return rc;
    }
    crane_axis_feedback_t out;
    switch (m_id) {
    case CRANE_MSG_TROLLEY_FEEDBACK: {
        struct crane_dbc_trolley_feedback_t m;
        (void)crane_dbc_trolley_feedback_unpack(&m, f->data, f->dlc);
        if (!crane_dbc_trolley_feedback_position_is_in_range(m.position)) {
            return rx_range_error(rx, "TrolleyFeedback.Position");
        }
        if (!crane_dbc_trolley_feedback_velocity_is_in_range(m.velocity)) {
            return rx_range_error(rx, "TrolleyFeedback.Velocity");
        }
        out.position = crane_dbc_trolley_feedback_position_decode(m.position);
        out.velocity = crane_dbc_trolley_feedback_velocity_decode(m.velocity);
        break;
    }
    case CRANE_MSG_SLEW_FEEDBACK: {
        struct crane_dbc_slew_feedback_t m;
        (void)crane_dbc_slew_feedback_unpack(&m, f->data, f->dlc);
        if (!crane_dbc_slew_feedback_angle_is_in_range(m.angle)) {
            return rx_range_error(rx, "SlewFeedback.Angle");
        }
        if (!crane_dbc_slew_feedback_rate_is_in_range(m.rate)) {
            return rx_range_error(rx, "SlewFeedback.Rate");
        }
        out.position = crane_dbc_slew_feedback_angle_decode(m.angle);
        out.velocity = crane_dbc_slew_feedback_rate_decode(m.rate);
        break;
    }
    case CRANE_MSG_LUFF_FEEDBACK: {
        struct crane_dbc_luff_feedback_t m;
        (void)crane_dbc_luff_feedback_unpack(&m, f->data, f->dlc);
        if (!crane_dbc_luff_feedback_angle_is_in_range(m.angle)) {
            return rx_range_error(rx, "LuffFeedback.Angle");
        }
        if (!crane_dbc_luff_feedback_rate_is_in_range(m.rate)) {
            return rx_range_error(rx, "LuffFeedback.Rate");
        }
        out.position = crane_dbc_luff_feedback_angle_decode(m.angle);
        out.velocity = crane_dbc_luff_feedback_rate_decode(m.rate);
        break;
    }
    default: { /* CRANE_MSG_HOIST_FEEDBACK: the precheck admits only these four */
        struct crane_dbc_hoist_feedback_t m;
        (void)crane_dbc_hoist_feedback_unpack(&m, f->data, f->dlc);
        if (!crane_dbc_hoist_feedback_length_is_in_range(m.length)) {
            return rx_range_error(rx, "HoistFeedback.Length");
        }
        if (!crane_dbc_hoist_feedback_speed_is_in_range(m.speed)) {
            return rx_range_error(rx, "HoistFeedback.Speed");
        }
        out.position = crane_dbc_hoist_feedback_length_decode(m.length);
        out.velocity = crane_dbc_hoist_feedback_speed_decode(m.speed);
        break;
    }
    }
    *v = out;
    if (msg != NULL) {
        *msg = m_id;
    }
    return rx_accept(rx);
}

int32_t crane_decode_rope_angle(crane_rx_t *rx, const crane_can_frame_t *f, crane_rope_angle_t *v)
{
    if ((rx == NULL) || (f == NULL) || (v == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    crane_msg_t msg = CRANE_MSG_COUNT;
    int32_t rc = rx_precheck(rx, f, CRANE_MSG_ROPE_ANGLE, CRANE_MSG_ROPE_ANGLE, &msg);
    if (rc != CRANE_CAN_OK) {
        return rc;
    }
    struct crane_dbc_rope_angle_t m;
    (void)crane_dbc_rope_angle_unpack(&m, f->data, f->dlc);
    if (!crane_dbc_rope_angle_angle_x_is_in_range(m.angle_x)) {
        return rx_range_error(rx, "RopeAngle.AngleX");
    }
    if (!crane_dbc_rope_angle_angle_y_is_in_range(m.angle_y)) {
        return rx_range_error(rx, "RopeAngle.AngleY");
    }
    v->valid = (m.valid != 0U);
    v->angle_x_rad = crane_dbc_rope_angle_angle_x_decode(m.angle_x);
    v->angle_y_rad = crane_dbc_rope_angle_angle_y_decode(m.angle_y);
    return rx_accept(rx);
}

int32_t crane_decode_drive_status(crane_rx_t *rx, const crane_can_frame_t *f, crane_msg_t *msg,
                                  crane_drive_status_t *v)
{
    if ((rx == NULL) || (f == NULL) || (v == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    crane_msg_t m_id = CRANE_MSG_COUNT;
    int32_t rc = rx_precheck(rx, f, CRANE_MSG_TROLLEY_STATUS, CRANE_MSG_HOIST_STATUS, &m_id);
    if (rc != CRANE_CAN_OK) {
        return rc;
    }
    /* Identical layouts (checked by test_codec against the DBC): one unpack. */
    struct crane_dbc_trolley_status_t m;
    (void)crane_dbc_trolley_status_unpack(&m, f->data, f->dlc);
    v->status_word = m.status_word;
    v->mode_display = m.mode_display;
    v->error_code = m.error_code;
    if (msg != NULL) {
        *msg = m_id;
    }
    return rx_accept(rx);
}

int32_t crane_decode_sync(crane_rx_t *rx, const crane_can_frame_t *f, uint8_t *counter)
{
    if ((rx == NULL) || (f == NULL) || (counter == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    crane_msg_t msg = CRANE_MSG_COUNT;
    int32_t rc = rx_precheck(rx, f, CRANE_MSG_SYNC, CRANE_MSG_SYNC, &msg);
    if (rc != CRANE_CAN_OK) {
        return rc;
    }
    struct crane_dbc_sync_t m;
    (void)crane_dbc_sync_unpack(&m, f->data, f->dlc);
    if (!crane_dbc_sync_sync_counter_is_in_range(m.sync_counter)) {
        return rx_range_error(rx, "Sync.SyncCounter");
    }
    *counter = m.sync_counter;
    return rx_accept(rx);
}

int32_t crane_decode_heartbeat(crane_rx_t *rx, const crane_can_frame_t *f, crane_msg_t *msg,
                               uint8_t *nmt_state)
{
    if ((rx == NULL) || (f == NULL) || (nmt_state == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    crane_msg_t m_id = CRANE_MSG_COUNT;
    int32_t rc = rx_precheck(rx, f, CRANE_MSG_HEARTBEAT_CTRL, CRANE_MSG_HEARTBEAT_ROPE_SENS, &m_id);
    if (rc != CRANE_CAN_OK) {
        return rc;
    }
    struct crane_dbc_heartbeat_ctrl_t m;
    (void)crane_dbc_heartbeat_ctrl_unpack(&m, f->data, f->dlc);
    if (!crane_dbc_heartbeat_ctrl_nmt_state_is_in_range(m.nmt_state)) {
        return rx_range_error(rx, "Heartbeat.NmtState");
    }
    *nmt_state = m.nmt_state;
    if (msg != NULL) {
        *msg = m_id;
    }
    return rx_accept(rx);
}

int32_t crane_decode_emcy(crane_rx_t *rx, const crane_can_frame_t *f, crane_msg_t *msg, crane_emcy_t *v)
{
    if ((rx == NULL) || (f == NULL) || (v == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    crane_msg_t m_id = CRANE_MSG_COUNT;
    int32_t rc = rx_precheck(rx, f, CRANE_MSG_EMCY_CTRL, CRANE_MSG_EMCY_ROPE_SENS, &m_id);
    if (rc != CRANE_CAN_OK) {
        return rc;
    }
    struct crane_dbc_emcy_ctrl_t m;
    (void)crane_dbc_emcy_ctrl_unpack(&m, f->data, f->dlc);
    v->error_code = m.error_code;
    v->error_register = m.error_register;
    v->crane_fault = m.crane_fault;
    v->detail = m.detail;
    if (msg != NULL) {
        *msg = m_id;
    }
    return rx_accept(rx);
}

int32_t crane_decode_any(crane_rx_t *rx, const crane_can_frame_t *f, crane_decoded_t *out)
{
    if ((rx == NULL) || (f == NULL) || (out == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    crane_msg_t msg = CRANE_MSG_COUNT;
    if (f->extended || f->remote) {
        return rx_reject(rx, CRANE_CAN_ERR_FORMAT);
    }
    if (crane_catalogue_find(f->id, &msg) != CRANE_CAN_OK) {
        return rx_reject(rx, CRANE_CAN_ERR_UNKNOWN_ID);
    }
    out->msg = msg;
    int32_t rc;
    if (msg == CRANE_MSG_SYNC) {
        rc = crane_decode_sync(rx, f, &out->sync_counter);
    } else if (is_emcy(msg)) {
        rc = crane_decode_emcy(rx, f, NULL, &out->emcy);
    } else if (msg == CRANE_MSG_COMMAND) {
        rc = crane_decode_command(rx, f, &out->command);
    } else if ((msg >= CRANE_MSG_TROLLEY_FEEDBACK) && (msg <= CRANE_MSG_HOIST_FEEDBACK)) {
        rc = crane_decode_axis_feedback(rx, f, NULL, &out->axis_feedback);
    } else if (msg == CRANE_MSG_ROPE_ANGLE) {
        rc = crane_decode_rope_angle(rx, f, &out->rope_angle);
    } else if (msg == CRANE_MSG_TROLLEY_SETPOINT) {
        rc = crane_decode_trolley_setpoint(rx, f, &out->trolley_setpoint);
    } else if ((msg == CRANE_MSG_SLEW_SETPOINT) || (msg == CRANE_MSG_LUFF_SETPOINT)) {
        rc = crane_decode_torque_setpoint(rx, f, NULL, &out->torque_setpoint);
    } else if (msg == CRANE_MSG_HOIST_SETPOINT) {
        rc = crane_decode_hoist_setpoint(rx, f, &out->hoist_setpoint);
    } else if ((msg >= CRANE_MSG_TROLLEY_STATUS) && (msg <= CRANE_MSG_HOIST_STATUS)) {
        rc = crane_decode_drive_status(rx, f, NULL, &out->drive_status);
    } else {
        rc = crane_decode_heartbeat(rx, f, NULL, &out->nmt_state);
    }
    return rc;
}

int32_t crane_rx_no_new_data(crane_rx_t *rx, crane_msg_t msg)
{
    if (rx == NULL) {
        return CRANE_CAN_ERR_NULL;
    }
    const crane_msg_info_t *info = crane_catalogue_info(msg);
    if ((info == NULL) || (!info->e2e)) {
        return CRANE_CAN_ERR_ARG;
    }
    crane_e2e_status_t st = CRANE_E2E_NO_NEW_DATA;
    (void)crane_e2e_check(&rx->e2e[msg], &rx->cfg, info->data_id, NULL, 0U, &st);
    rx->counters.no_new_data++;
    return CRANE_CAN_OK;
}
