/*
 * The cia402 bus profile of the CAN mapping (craneruntime/canmap.h, docs/CAN.md "Profile cia402"):
 * the drives' TPDOs into the program's inputs, each drive's RPDOs from the CiA 402 master
 * (cia402_master.h) and the refusal text of a drive that does not reach what is asked of it.
 */
#include <stddef.h>
#include <string.h>

#include "canmap_internal.h"
#include "cranecan/cia402.h"
#include "craneruntime/canmap.h"

/* Every frame of the mapping leaves through here (canmap_internal.h): below both files, so that the
 * calls between them go one way. */
void crane_canmap_count_send(crane_canmap_t *map, int32_t enc, const crane_can_frame_t *f)
{
    if (enc != CRANE_CAN_OK) {
        map->counters.tx_errors++;
    } else if (crane_can_port_send(map->port, f) != CRANE_CAN_OK) {
        map->counters.tx_errors++;
    } else {
        map->counters.tx_frames++;
    }
}

int32_t crane_canmap_set_cia402(crane_canmap_t *map, bool on, const crane_cia402_scale_t *scale, uint32_t boot_cycles,
                                uint32_t enable_cycles)
{
    int32_t st = CRANE_RT_OK;
    uint32_t a;
    if (map == NULL) {
        st = CRANE_RT_E_NULL;
    } else if (!on) {
        map->cia402 = false; /* native */
    } else if (scale == NULL) {
        st = CRANE_RT_E_NULL;
    } else if ((boot_cycles == 0U) || (enable_cycles == 0U)) {
        st = CRANE_RT_E_CONFIG;
    } else {
        for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            crane_cia402_scale_t chk;
            if (map->machine->axis[a].effort &&
                (crane_cia402_scale_init(&chk, scale[a].ratio, scale[a].rated_torque, scale[a].max_torque) != CRANE_RT_OK)) {
                st = CRANE_RT_E_CONFIG;
            }
        }
        if (st == CRANE_RT_OK) {
            map->cia402 = true;
            map->cia402_reported = -1;
            map->cia402_boot_cycles = boot_cycles;
            map->cia402_enable_cycles = enable_cycles;
            for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
                map->scale[a] = scale[a];
                (void)memset(&map->drive[a], 0, sizeof(map->drive[a]));
            }
        }
    }
    return st;
}

/* s appended to text at *n, bounded by cap (always terminated) */
static void put_text(char *text, uint32_t cap, uint32_t *n, const char *s)
{
    uint32_t i = 0U;
    while ((s[i] != '\0') && ((*n + 1U) < cap)) {
        text[*n] = s[i];
        (*n)++;
        i++;
    }
    text[*n] = '\0';
}

static void put_uint(char *text, uint32_t cap, uint32_t *n, uint32_t v, uint32_t base, uint32_t digits)
{
    static const char HEX[] = "0123456789ABCDEF";
    char buf[12];
    uint32_t k = 0U;
    uint32_t x = v;
    do {
        buf[k] = HEX[x % base];
        k++;
        x /= base;
    } while (((x > 0U) || (k < digits)) && (k < (uint32_t)sizeof(buf)));
    while (k > 0U) {
        char one[2];
        k--;
        one[0] = buf[k];
        one[1] = '\0';
        put_text(text, cap, n, one);
    }
}

int32_t crane_canmap_cia402_refusal(const crane_canmap_t *map, char *text, uint32_t cap)
{
    static const char *const AXIS_NAME[CRANE_AXIS_COUNT] = {"trolley", "slew", "luff", "hoist", "ropesens"};
    static const uint32_t AXIS_NODE[CRANE_AXIS_COUNT] = {CRANE_NODE_TROLLEY, CRANE_NODE_SLEW, CRANE_NODE_LUFF,
                                                         CRANE_NODE_HOIST, CRANE_NODE_ROPESENS};
    static const char *const WANT_NAME[] = {"ready to switch on", "switched on", "operation enabled",
                                            "quick stop active"};
    int32_t axis = -1;
    if ((map == NULL) || (text == NULL) || (cap == 0U)) {
        axis = CRANE_RT_E_NULL;
    } else {
        uint32_t n = 0U;
        uint32_t a;
        text[0] = '\0';
        for (a = 0U; (a < (uint32_t)CRANE_AXIS_COUNT) && (axis < 0); a++) {
            const crane_cia402_drive_t *d = &map->drive[a];
            if (map->cia402 && map->machine->axis[a].drive && d->timed_out) {
                const uint32_t bound = ((d->want == CRANE_CIA402_WANT_ENABLED) || (d->want == CRANE_CIA402_WANT_QUICK_STOP))
                                           ? map->cia402_enable_cycles
                                           : map->cia402_boot_cycles;
                axis = (int32_t)a;
                put_text(text, cap, &n, "CiA 402: node ");
                put_uint(text, cap, &n, AXIS_NODE[a], 10U, 1U);
                put_text(text, cap, &n, " (");
                put_text(text, cap, &n, AXIS_NAME[a]);
                put_text(text, cap, &n, ") statusword ");
                if (d->seen) {
                    put_text(text, cap, &n, "0x");
                    put_uint(text, cap, &n, d->statusword, 16U, 4U);
                    put_text(text, cap, &n, " (");
                    put_text(text, cap, &n, crane_cia402_state_name(crane_cia402_state_of(d->statusword)));
                    put_text(text, cap, &n, ")");
                } else {
                    put_text(text, cap, &n, "never received");
                }
                put_text(text, cap, &n, ": not ");
                put_text(text, cap, &n, WANT_NAME[(uint32_t)d->want & 3U]);
                put_text(text, cap, &n, " after ");
                put_uint(text, cap, &n, bound, 10U, 1U);
                put_text(text, cap, &n, " scans");
            }
        }
    }
    return axis;
}

const char *crane_canmap_cia402_news(crane_canmap_t *map)
{
    const char *text = NULL;
    if (map != NULL) {
        const int32_t ax = crane_canmap_cia402_refusal(map, map->cia402_text, (uint32_t)sizeof(map->cia402_text));
        if ((ax >= 0) && (ax != map->cia402_reported)) {
            text = map->cia402_text;
        }
        map->cia402_reported = ax;
    }
    return text;
}

static int32_t cia402_axis_of_node(uint32_t node)
{
    int32_t a = -1;
    if (node == CRANE_NODE_TROLLEY) {
        a = (int32_t)CRANE_AXIS_TROLLEY;
    } else if (node == CRANE_NODE_SLEW) {
        a = (int32_t)CRANE_AXIS_SLEW;
    } else if (node == CRANE_NODE_LUFF) {
        a = (int32_t)CRANE_AXIS_LUFF;
    } else {
        a = (int32_t)CRANE_AXIS_HOIST; /* the codec's table has no other sender */
    }
    return a;
}

/* A frame of the cia402 profile's drive TPDOs (cranecan/cia402.h): false for any other frame. No E2E
 * (docs/CAN.md): length and DBC range are checked; a motion frame counts as arrived for the lock-step
 * wait even when it fails them, as a native feedback frame does. */
bool crane_canmap_take_cia402(crane_canmap_t *map, const crane_can_frame_t *f)
{
    crane_cia402_rx_t r;
    const int32_t rc = crane_cia402_decode(f, &r);
    bool mine = (r.kind != CRANE_CIA402_RX_NONE);
    if (mine) {
        const int32_t a = cia402_axis_of_node(r.node);
        if (!map->machine->axis[a].required) {
            map->counters.rx_ignored++;
        } else {
            if (r.kind == CRANE_CIA402_RX_MOTION) {
                map->arrived |= (1U << (uint32_t)a);
            }
            if (rc != CRANE_CAN_OK) {
                map->counters.rx_rejected++;
            } else if (r.kind == CRANE_CIA402_RX_MOTION) {
                map->counters.rx_frames++;
                map->pending.axis[a].valid = true;
                map->pending.axis[a].position = r.position;
                map->pending.axis[a].velocity = r.velocity;
            } else {
                map->counters.rx_frames++;
                map->pending.node[a].received = true;
                map->pending.node[a].status_word = r.statusword;
                map->pending.node[a].error_code = r.error_code;
                (void)crane_cia402_drive_status(&map->drive[a], r.statusword);
            }
        }
    }
    return mine;
}

/* The cia402 profile's frames of one drive: its controlword from the master (cia402_master.h) with the
 * torque in per-mille of its rated torque (CST) or the hoist's rope length and speed feed-forward (CSP). */
void crane_canmap_send_cia402(crane_canmap_t *map, crane_axis_t axis, const crane_program_outputs_t *out)
{
    static const uint32_t NODE[CRANE_AXIS_COUNT] = {CRANE_NODE_TROLLEY, CRANE_NODE_SLEW, CRANE_NODE_LUFF,
                                                    CRANE_NODE_HOIST, CRANE_NODE_ROPESENS};
    const bool hoist = (axis == CRANE_AXIS_HOIST);
    const crane_cia402_want_t want = crane_cia402_want_of(out, hoist);
    const uint32_t bound = ((want == CRANE_CIA402_WANT_ENABLED) || (want == CRANE_CIA402_WANT_QUICK_STOP))
                               ? map->cia402_enable_cycles
                               : map->cia402_boot_cycles;
    uint16_t cw = 0U;
    crane_can_frame_t f;
    (void)crane_cia402_drive_step(&map->drive[axis], want, out->fault_reset, bound, &cw);
    if (hoist) {
        crane_cia402_position_control_t pc;
        const bool follow = (want == CRANE_CIA402_WANT_ENABLED);
        pc.controlword = cw;
        pc.mode = CRANE_CIA402_MODE_CSP;
        pc.target_position = out->hoist_length;
        crane_canmap_count_send(map, crane_cia402_encode_position_control(&pc, &f), &f);
        crane_canmap_count_send(map, crane_cia402_encode_velocity_offset(follow ? out->hoist_speed : 0.0, &f), &f);
    } else {
        crane_cia402_torque_control_t tc;
        int16_t pm = 0;
        const int32_t conv = crane_cia402_per_mille(&map->scale[axis], out->effort[axis], &pm);
        tc.controlword = cw;
        tc.mode = CRANE_CIA402_MODE_CST;
        tc.target_torque = pm;
        /* beyond the drive's max torque: refused, never clamped (the drive's RPDO watchdog reacts) */
        crane_canmap_count_send(map, (conv == CRANE_RT_OK) ? crane_cia402_encode_torque_control(NODE[axis], &tc, &f) : CRANE_CAN_ERR_RANGE,
             &f);
    }
}
