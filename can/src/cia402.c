/*
 * The cia402 profile's drive PDOs (cranecan/cia402.h): range checks and framing around cantools'
 * code generated from can/crane_cia402.dbc. Every signal is checked against its DBC range on both
 * sides; a frame of the profile with a wrong length is refused before unpacking.
 */
#include <stddef.h>
#include <string.h>

#include "crane402_dbc.h"
#include "cranecan/catalogue_gen.h"
#include "cranecan/cia402.h"

static void frame_init(crane_can_frame_t *out, uint32_t id, uint8_t dlc)
{
    (void)memset(out, 0, sizeof(*out));
    out->id = id;
    out->dlc = dlc;
}

/* The three torque drives' RPDO1s have one layout (crane_cia402.dbc; tests/can checks it against the DBC):
 * packed with the trolley's generated code under each drive's identifier. */
int32_t crane_cia402_encode_torque_control(uint32_t node, const crane_cia402_torque_control_t *v,
                                           crane_can_frame_t *out)
{
    int32_t rc = CRANE_CAN_OK;
    uint32_t id = 0U;
    if ((v == NULL) || (out == NULL)) {
        rc = CRANE_CAN_ERR_NULL;
    } else {
        if (node == CRANE_NODE_TROLLEY) {
            id = CRANE402_DBC_TROLLEY402_CONTROL_FRAME_ID;
        } else if (node == CRANE_NODE_SLEW) {
            id = CRANE402_DBC_SLEW402_CONTROL_FRAME_ID;
        } else if (node == CRANE_NODE_LUFF) {
            id = CRANE402_DBC_LUFF402_CONTROL_FRAME_ID;
        } else {
            rc = CRANE_CAN_ERR_ARG;
        }
    }
    if ((rc == CRANE_CAN_OK) && (id != 0U)) {
        struct crane402_dbc_trolley402_control_t m;
        (void)crane402_dbc_trolley402_control_init(&m);
        m.controlword = v->controlword;
        m.modes_of_operation = v->mode;
        m.target_torque = v->target_torque;
        frame_init(out, id, (uint8_t)CRANE402_DBC_TROLLEY402_CONTROL_LENGTH);
        (void)crane402_dbc_trolley402_control_pack(out->data, &m, sizeof(out->data));
    }
    return rc;
}

int32_t crane_cia402_encode_position_control(const crane_cia402_position_control_t *v, crane_can_frame_t *out)
{
    int32_t rc = CRANE_CAN_OK;
    if ((v == NULL) || (out == NULL)) {
        rc = CRANE_CAN_ERR_NULL;
    } else if (!crane402_dbc_hoist402_control_target_position_is_in_phys_range(v->target_position)) {
        rc = CRANE_CAN_ERR_RANGE; /* also NaN */
    } else {
        struct crane402_dbc_hoist402_control_t m;
        (void)crane402_dbc_hoist402_control_init(&m);
        m.controlword = v->controlword;
        m.modes_of_operation = v->mode;
        m.target_position = crane402_dbc_hoist402_control_target_position_encode(v->target_position);
        frame_init(out, CRANE402_DBC_HOIST402_CONTROL_FRAME_ID, (uint8_t)CRANE402_DBC_HOIST402_CONTROL_LENGTH);
        (void)crane402_dbc_hoist402_control_pack(out->data, &m, sizeof(out->data));
    }
    return rc;
}

int32_t crane_cia402_encode_velocity_offset(double velocity, crane_can_frame_t *out)
{
    int32_t rc = CRANE_CAN_OK;
    if (out == NULL) {
        rc = CRANE_CAN_ERR_NULL;
    } else if (!crane402_dbc_hoist402_velocity_offset_velocity_offset_is_in_phys_range(velocity)) {
        rc = CRANE_CAN_ERR_RANGE;
    } else {
        struct crane402_dbc_hoist402_velocity_offset_t m;
        (void)crane402_dbc_hoist402_velocity_offset_init(&m);
        m.velocity_offset = crane402_dbc_hoist402_velocity_offset_velocity_offset_encode(velocity);
        frame_init(out, CRANE402_DBC_HOIST402_VELOCITY_OFFSET_FRAME_ID,
                   (uint8_t)CRANE402_DBC_HOIST402_VELOCITY_OFFSET_LENGTH);
        (void)crane402_dbc_hoist402_velocity_offset_pack(out->data, &m, sizeof(out->data));
    }
    return rc;
}

/* A drive's motion TPDO: one bit layout for all four (the trolley's code unpacks), each with its own
 * scaling and range (the DBC's per message). */
static int32_t decode_motion(const crane_can_frame_t *f, crane_cia402_rx_t *out)
{
    int32_t rc = CRANE_CAN_OK;
    struct crane402_dbc_trolley402_motion_t m;
    bool ok = false;
    (void)crane402_dbc_trolley402_motion_unpack(&m, f->data, f->dlc);
    if (f->id == CRANE402_DBC_TROLLEY402_MOTION_FRAME_ID) {
        ok = crane402_dbc_trolley402_motion_position_actual_is_in_range(m.position_actual) &&
             crane402_dbc_trolley402_motion_velocity_actual_is_in_range(m.velocity_actual);
        out->position = crane402_dbc_trolley402_motion_position_actual_decode(m.position_actual);
        out->velocity = crane402_dbc_trolley402_motion_velocity_actual_decode(m.velocity_actual);
    } else if (f->id == CRANE402_DBC_SLEW402_MOTION_FRAME_ID) {
        ok = crane402_dbc_slew402_motion_position_actual_is_in_range(m.position_actual) &&
             crane402_dbc_slew402_motion_velocity_actual_is_in_range(m.velocity_actual);
        out->position = crane402_dbc_slew402_motion_position_actual_decode(m.position_actual);
        out->velocity = crane402_dbc_slew402_motion_velocity_actual_decode(m.velocity_actual);
    } else if (f->id == CRANE402_DBC_LUFF402_MOTION_FRAME_ID) {
        ok = crane402_dbc_luff402_motion_position_actual_is_in_range(m.position_actual) &&
             crane402_dbc_luff402_motion_velocity_actual_is_in_range(m.velocity_actual);
        out->position = crane402_dbc_luff402_motion_position_actual_decode(m.position_actual);
        out->velocity = crane402_dbc_luff402_motion_velocity_actual_decode(m.velocity_actual);
    } else {
        ok = crane402_dbc_hoist402_motion_position_actual_is_in_range(m.position_actual) &&
             crane402_dbc_hoist402_motion_velocity_actual_is_in_range(m.velocity_actual);
        out->position = crane402_dbc_hoist402_motion_position_actual_decode(m.position_actual);
        out->velocity = crane402_dbc_hoist402_motion_velocity_actual_decode(m.velocity_actual);
    }
    if (!ok) {
        out->position = 0.0;
        out->velocity = 0.0;
        rc = CRANE_CAN_ERR_RANGE;
    }
    return rc;
}

/* A drive's status TPDO: one layout for all four, every raw value in range (full-width integers). */
static void decode_status(const crane_can_frame_t *f, crane_cia402_rx_t *out)
{
    struct crane402_dbc_trolley402_status_t m;
    (void)crane402_dbc_trolley402_status_unpack(&m, f->data, f->dlc);
    out->statusword = m.statusword;
    out->mode_display = m.modes_display;
    out->torque_actual = m.torque_actual;
    out->error_code = m.error_code;
}

typedef struct {
    uint32_t id;
    uint8_t dlc;
    crane_cia402_rx_kind_t kind;
    uint32_t node;
} rx_frame_t;

int32_t crane_cia402_decode(const crane_can_frame_t *f, crane_cia402_rx_t *out)
{
    static const rx_frame_t RX_FRAMES[8] = {
        {CRANE402_DBC_TROLLEY402_MOTION_FRAME_ID, CRANE402_DBC_TROLLEY402_MOTION_LENGTH, CRANE_CIA402_RX_MOTION, CRANE_NODE_TROLLEY},
        {CRANE402_DBC_SLEW402_MOTION_FRAME_ID, CRANE402_DBC_SLEW402_MOTION_LENGTH, CRANE_CIA402_RX_MOTION, CRANE_NODE_SLEW},
        {CRANE402_DBC_LUFF402_MOTION_FRAME_ID, CRANE402_DBC_LUFF402_MOTION_LENGTH, CRANE_CIA402_RX_MOTION, CRANE_NODE_LUFF},
        {CRANE402_DBC_HOIST402_MOTION_FRAME_ID, CRANE402_DBC_HOIST402_MOTION_LENGTH, CRANE_CIA402_RX_MOTION, CRANE_NODE_HOIST},
        {CRANE402_DBC_TROLLEY402_STATUS_FRAME_ID, CRANE402_DBC_TROLLEY402_STATUS_LENGTH, CRANE_CIA402_RX_STATUS, CRANE_NODE_TROLLEY},
        {CRANE402_DBC_SLEW402_STATUS_FRAME_ID, CRANE402_DBC_SLEW402_STATUS_LENGTH, CRANE_CIA402_RX_STATUS, CRANE_NODE_SLEW},
        {CRANE402_DBC_LUFF402_STATUS_FRAME_ID, CRANE402_DBC_LUFF402_STATUS_LENGTH, CRANE_CIA402_RX_STATUS, CRANE_NODE_LUFF},
        {CRANE402_DBC_HOIST402_STATUS_FRAME_ID, CRANE402_DBC_HOIST402_STATUS_LENGTH, CRANE_CIA402_RX_STATUS, CRANE_NODE_HOIST},
    };
    int32_t rc = CRANE_CAN_ERR_UNKNOWN_ID;
    if ((f == NULL) || (out == NULL)) {
        rc = CRANE_CAN_ERR_NULL;
    } else {
        uint32_t i;
        (void)memset(out, 0, sizeof(*out));
        for (i = 0U; i < 8U; i++) {
            if ((RX_FRAMES[i].id == f->id) && !f->extended) {
                out->kind = RX_FRAMES[i].kind;
                out->node = RX_FRAMES[i].node;
                if (f->remote || (f->dlc != RX_FRAMES[i].dlc)) {
                    rc = CRANE_CAN_ERR_DLC;
                } else {
                    rc = CRANE_CAN_OK;
                }
            }
        }
        if (rc == CRANE_CAN_OK) {
            if (out->kind == CRANE_CIA402_RX_MOTION) {
                rc = decode_motion(f, out);
            } else {
                decode_status(f, out);
            }
        }
    }
    return rc;
}
