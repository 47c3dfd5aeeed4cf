/*
 * CiA 301 SDO client, expedited transfers, for the boot configuration (craneruntime/sdo_client.h).
 */
#include <stddef.h>
#include <stdio.h> /* cppcheck-suppress misra-c2012-21.6 ; the refusal text, outside the control path */
#include <string.h>

#include "craneruntime/sdo_client.h"
#include "craneruntime/status.h"

#define NS_PER_S 1000000000LL
#define TIMEOUT_MIN_S 0.001
#define TIMEOUT_MAX_S 60.0
#define CMD_MASK 0xE0U
#define CCS_DOWNLOAD 0x20U        /* initiate download request (ccs 1) */
#define CCS_UPLOAD 0x40U          /* initiate upload request (ccs 2) */
#define SCS_UPLOAD 0x40U          /* initiate upload response (scs 2) */
#define SCS_DOWNLOAD 0x60U        /* initiate download response (scs 3) */
#define CS_ABORT 0x80U            /* abort transfer (either side) */
#define BIT_EXPEDITED 0x02U
#define BIT_SIZE 0x01U
#define ABORT_TIMEOUT 0x05040000U /* SDO protocol timed out: sent to the node on our timeout */

typedef struct {
    uint32_t code;
    const char *name;
} abort_name_t;

const char *crane_sdo_abort_name(uint32_t code)
{
    /* CiA 301 Table 22 (SDO abort codes). */
    static const abort_name_t ABORT_NAMES[] = {
        {0x05030000U, "toggle bit not alternated"},
        {0x05040000U, "SDO protocol timed out"},
        {0x05040001U, "client/server command specifier not valid or unknown"},
        {0x05040002U, "invalid block size"},
        {0x05040003U, "invalid sequence number"},
        {0x05040004U, "CRC error"},
        {0x05040005U, "out of memory"},
        {0x06010000U, "unsupported access to an object"},
        {0x06010001U, "attempt to read a write only object"},
        {0x06010002U, "attempt to write a read only object"},
        {0x06020000U, "object does not exist in the object dictionary"},
        {0x06040041U, "object cannot be mapped to the PDO"},
        {0x06040042U, "the number and length of the objects to be mapped would exceed the PDO length"},
        {0x06040043U, "general parameter incompatibility"},
        {0x06040047U, "general internal incompatibility in the device"},
        {0x06060000U, "access failed due to a hardware error"},
        {0x06070010U, "data type does not match, length of service parameter does not match"},
        {0x06070012U, "data type does not match, length of service parameter too high"},
        {0x06070013U, "data type does not match, length of service parameter too low"},
        {0x06090011U, "sub-index does not exist"},
        {0x06090030U, "invalid value for parameter"},
        {0x06090031U, "value of parameter written too high"},
        {0x06090032U, "value of parameter written too low"},
        {0x06090036U, "maximum value is less than minimum value"},
        {0x060A0023U, "resource not available: SDO connection"},
        {0x08000000U, "general error"},
        {0x08000020U, "data cannot be transferred or stored to the application"},
        {0x08000021U, "data cannot be transferred or stored to the application because of local control"},
        {0x08000022U, "data cannot be transferred or stored to the application because of the present device state"},
        {0x08000023U, "object dictionary dynamic generation failed or no object dictionary is present"},
        {0x08000024U, "no data available"},
    };
    const char *name = "unknown abort code";
    uint32_t i;
    for (i = 0U; i < (uint32_t)(sizeof(ABORT_NAMES) / sizeof(ABORT_NAMES[0])); i++) {
        if (ABORT_NAMES[i].code == code) {
            name = ABORT_NAMES[i].name;
        }
    }
    return name;
}

int32_t crane_sdo_init(crane_sdo_client_t *c, crane_can_port_t *port, uint8_t node, double timeout_s)
{
    int32_t st = CRANE_RT_OK;
    if ((c == NULL) || (port == NULL)) {
        st = CRANE_RT_E_NULL;
    } else if ((node < 1U) || (node > 127U) || !(timeout_s >= TIMEOUT_MIN_S) || !(timeout_s <= TIMEOUT_MAX_S)) {
        st = CRANE_RT_E_CONFIG;
    } else {
        (void)memset(c, 0, sizeof(*c));
        c->port = port;
        c->node = node;
        c->timeout_ns = (int64_t)(timeout_s * (double)NS_PER_S);
        c->state = CRANE_SDO_IDLE;
    }
    return st;
}

static uint32_t mask_of(uint8_t size)
{
    static const uint32_t MASK[4] = {0xFFU, 0xFFFFU, 0xFFFFFFU, 0xFFFFFFFFU};
    return ((size >= 1U) && (size <= 4U)) ? MASK[size - 1U] : 0U;
}

int32_t crane_sdo_add(crane_sdo_client_t *c, bool upload, uint16_t index, uint8_t sub, uint8_t size, uint32_t value)
{
    int32_t st = CRANE_RT_OK;
    if (c == NULL) {
        st = CRANE_RT_E_NULL;
    } else if ((c->n >= CRANE_SDO_PLAN_MAX) || (size < 1U) || (size > 4U) || ((value & ~mask_of(size)) != 0U) ||
               (c->state == CRANE_SDO_FAILED) || (c->state == CRANE_SDO_DONE)) {
        st = CRANE_RT_E_CONFIG;
    } else {
        crane_sdo_request_t *r = &c->plan[c->n];
        r->index = index;
        r->sub = sub;
        r->size = size;
        r->upload = upload;
        r->value = value;
        c->n++;
        c->state = CRANE_SDO_BUSY;
    }
    return st;
}

/* The writes of one PDO (CiA 301 7.5.2.35/36: disable, map count 0, entries, count, enable). */
static int32_t add_pdo_writes(crane_sdo_client_t *c, const crane_sdo_cfg_pdo_t *p, const uint32_t *map)
{
    int32_t st = crane_sdo_add(c, false, p->comm_index, 1U, 4U, p->cob_id | CRANE_SDO_COB_ID_INVALID);
    uint32_t k;
    st = (st == CRANE_RT_OK) ? crane_sdo_add(c, false, p->map_index, 0U, 1U, 0U) : st;
    for (k = 0U; (k < (uint32_t)p->n_entries) && (st == CRANE_RT_OK); k++) {
        st = crane_sdo_add(c, false, p->map_index, (uint8_t)(k + 1U), 4U, map[p->first_entry + k]);
    }
    st = (st == CRANE_RT_OK) ? crane_sdo_add(c, false, p->map_index, 0U, 1U, p->n_entries) : st;
    st = (st == CRANE_RT_OK) ? crane_sdo_add(c, false, p->comm_index, 2U, 1U, p->trans_type) : st;
    st = (st == CRANE_RT_OK) ? crane_sdo_add(c, false, p->comm_index, 1U, 4U, p->cob_id) : st;
    return st;
}

static int32_t add_pdo_reads(crane_sdo_client_t *c, const crane_sdo_cfg_pdo_t *p, const uint32_t *map)
{
    int32_t st = crane_sdo_add(c, true, p->comm_index, 1U, 4U, p->cob_id);
    uint32_t k;
    st = (st == CRANE_RT_OK) ? crane_sdo_add(c, true, p->comm_index, 2U, 1U, p->trans_type) : st;
    st = (st == CRANE_RT_OK) ? crane_sdo_add(c, true, p->map_index, 0U, 1U, p->n_entries) : st;
    for (k = 0U; (k < (uint32_t)p->n_entries) && (st == CRANE_RT_OK); k++) {
        st = crane_sdo_add(c, true, p->map_index, (uint8_t)(k + 1U), 4U, map[p->first_entry + k]);
    }
    return st;
}

int32_t crane_sdo_plan_node(crane_sdo_client_t *c, bool cia402)
{
    int32_t st = CRANE_RT_E_CONFIG;
    if (c == NULL) {
        st = CRANE_RT_E_NULL;
    } else {
        /* the profile's tables (gen_eds.py --c-out): the native maps would not fit a CiA 402 drive */
        const crane_sdo_cfg_node_t *nodes = cia402 ? crane_sdo_cfg402_node : crane_sdo_cfg_node;
        const crane_sdo_cfg_pdo_t *pdos = cia402 ? crane_sdo_cfg402_pdo : crane_sdo_cfg_pdo;
        const uint32_t *map = cia402 ? crane_sdo_cfg402_map : crane_sdo_cfg_map;
        const uint32_t n_nodes = cia402 ? (uint32_t)CRANE_SDO_CFG402_NODES : (uint32_t)CRANE_SDO_CFG_NODES;
        uint32_t i;
        for (i = 0U; i < n_nodes; i++) {
            const crane_sdo_cfg_node_t *nd = &nodes[i];
            if (nd->node_id == c->node) {
                uint32_t p;
                st = CRANE_RT_OK;
                for (p = 0U; (p < (uint32_t)nd->n_pdos) && (st == CRANE_RT_OK); p++) {
                    st = add_pdo_writes(c, &pdos[nd->first_pdo + p], map);
                }
                st = (st == CRANE_RT_OK) ? crane_sdo_add(c, false, 0x1017U, 0U, 2U, nd->heartbeat_ms) : st;
                for (p = 0U; (p < (uint32_t)nd->n_pdos) && (st == CRANE_RT_OK); p++) {
                    st = add_pdo_reads(c, &pdos[nd->first_pdo + p], map);
                }
                st = (st == CRANE_RT_OK) ? crane_sdo_add(c, true, 0x1017U, 0U, 2U, nd->heartbeat_ms) : st;
            }
        }
    }
    return st;
}

static void put_mux(crane_can_frame_t *f, uint16_t index, uint8_t sub)
{
    f->data[1] = (uint8_t)(index & 0xFFU);
    f->data[2] = (uint8_t)(index >> 8U);
    f->data[3] = sub;
}

static void put_u32(uint8_t *d, uint32_t v)
{
    d[0] = (uint8_t)(v & 0xFFU);
    d[1] = (uint8_t)((v >> 8U) & 0xFFU);
    d[2] = (uint8_t)((v >> 16U) & 0xFFU);
    d[3] = (uint8_t)(v >> 24U);
}

static uint32_t get_u32(const uint8_t *d)
{
    return (uint32_t)d[0] | ((uint32_t)d[1] << 8U) | ((uint32_t)d[2] << 16U) | ((uint32_t)d[3] << 24U);
}

static bool send_request(crane_sdo_client_t *c, const crane_sdo_request_t *r)
{
    crane_can_frame_t f;
    (void)memset(&f, 0, sizeof(f));
    f.id = CRANE_SDO_RX_BASE + (uint32_t)c->node;
    f.dlc = 8U;
    if (r->upload) {
        f.data[0] = (uint8_t)CCS_UPLOAD;
    } else {
        /* expedited, size indicated: n = 4 - size bytes of data[4..7] carry nothing */
        f.data[0] = (uint8_t)(CCS_DOWNLOAD | ((4U - (uint32_t)r->size) << 2U) | BIT_EXPEDITED | BIT_SIZE);
        put_u32(&f.data[4], r->value);
    }
    put_mux(&f, r->index, r->sub);
    return crane_can_port_send(c->port, &f) == CRANE_CAN_OK;
}

static void send_abort(crane_sdo_client_t *c, const crane_sdo_request_t *r, uint32_t code)
{
    crane_can_frame_t f;
    (void)memset(&f, 0, sizeof(f));
    f.id = CRANE_SDO_RX_BASE + (uint32_t)c->node;
    f.dlc = 8U;
    f.data[0] = (uint8_t)CS_ABORT;
    put_mux(&f, r->index, r->sub);
    put_u32(&f.data[4], code);
    (void)crane_can_port_send(c->port, &f); /* best effort: the refusal follows anyway */
}

static void fail(crane_sdo_client_t *c, crane_sdo_fail_t why)
{
    c->fail = why;
    c->state = CRANE_SDO_FAILED;
    c->waiting = false;
}

/* The answer to an upload: expedited, of the request's size (or unspecified), value as written. */
static void upload_answer(crane_sdo_client_t *c, const crane_sdo_request_t *r, const crane_can_frame_t *f)
{
    const uint32_t cmd = (uint32_t)f->data[0];
    if ((cmd & BIT_EXPEDITED) == 0U) {
        fail(c, CRANE_SDO_FAIL_PROTOCOL); /* segmented: none of the configured objects needs it */
    } else if (((cmd & BIT_SIZE) != 0U) && ((4U - ((cmd >> 2U) & 3U)) != (uint32_t)r->size)) {
        fail(c, CRANE_SDO_FAIL_PROTOCOL);
    } else {
        c->got = get_u32(&f->data[4]) & mask_of(r->size);
        if (c->got != r->value) {
            fail(c, CRANE_SDO_FAIL_MISMATCH);
        }
    }
}

void crane_sdo_frame(crane_sdo_client_t *c, const crane_can_frame_t *f)
{
    if ((c != NULL) && (f != NULL) && (c->state == CRANE_SDO_BUSY) && c->waiting && !f->extended && !f->remote &&
        (f->id == (CRANE_SDO_TX_BASE + (uint32_t)c->node))) {
        const crane_sdo_request_t *r = &c->plan[c->next];
        const uint32_t cs = (uint32_t)f->data[0] & CMD_MASK;
        const bool same = (f->dlc == 8U) && (f->data[1] == (uint8_t)(r->index & 0xFFU)) &&
                          (f->data[2] == (uint8_t)(r->index >> 8U)) && (f->data[3] == r->sub);
        c->responses++;
        if ((cs == CS_ABORT) && (f->dlc == 8U)) {
            c->abort_code = get_u32(&f->data[4]);
            fail(c, CRANE_SDO_FAIL_ABORT);
        } else if (!same) {
            fail(c, CRANE_SDO_FAIL_PROTOCOL);
        } else if (r->upload && (cs == SCS_UPLOAD)) {
            upload_answer(c, r, f);
        } else if (!r->upload && (cs == SCS_DOWNLOAD)) {
            /* written */
        } else {
            fail(c, CRANE_SDO_FAIL_PROTOCOL);
        }
        if (c->state == CRANE_SDO_BUSY) {
            c->waiting = false;
            c->next++;
            if (c->next >= c->n) {
                c->state = CRANE_SDO_DONE;
            }
        }
    }
}

crane_sdo_state_t crane_sdo_step(crane_sdo_client_t *c, int64_t now_ns)
{
    crane_sdo_state_t s = CRANE_SDO_FAILED;
    if (c != NULL) {
        if ((c->state == CRANE_SDO_BUSY) && !c->waiting) {
            if (send_request(c, &c->plan[c->next])) {
                c->waiting = true;
                c->sent_ns = now_ns;
                c->requests++;
            } else {
                fail(c, CRANE_SDO_FAIL_IO);
            }
        } else if ((c->state == CRANE_SDO_BUSY) && ((now_ns - c->sent_ns) > c->timeout_ns)) {
            send_abort(c, &c->plan[c->next], ABORT_TIMEOUT);
            fail(c, CRANE_SDO_FAIL_TIMEOUT);
        } else {
            /* waiting within the bound, or final */
        }
        s = c->state;
    }
    return s;
}

void crane_sdo_fail_text(const crane_sdo_client_t *c, char *buf, uint32_t size)
{
    if ((buf != NULL) && (size > 0U)) {
        if ((c == NULL) || (c->state != CRANE_SDO_FAILED) || (c->next >= c->n)) {
            (void)snprintf(buf, (size_t)size, "none");
        } else {
            const crane_sdo_request_t *r = &c->plan[c->next];
            char what[48];
            const int32_t width = 2 * (int32_t)r->size;
            if (r->upload) {
                (void)snprintf(what, sizeof(what), "upload 0x%04X:%02X", (unsigned)r->index, (unsigned)r->sub);
            } else {
                (void)snprintf(what, sizeof(what), "download 0x%04X:%02X = 0x%0*X", (unsigned)r->index,
                               (unsigned)r->sub, (int)width, (unsigned)r->value);
            }
            if (c->fail == CRANE_SDO_FAIL_ABORT) {
                (void)snprintf(buf, (size_t)size, "%s: aborted by the node, 0x%08X (%s)", what, (unsigned)c->abort_code,
                               crane_sdo_abort_name(c->abort_code));
            } else if (c->fail == CRANE_SDO_FAIL_TIMEOUT) {
                (void)snprintf(buf, (size_t)size, "%s: no response within sdo_timeout = %.3g s", what,
                               (double)c->timeout_ns / (double)NS_PER_S);
            } else if (c->fail == CRANE_SDO_FAIL_MISMATCH) {
                (void)snprintf(buf, (size_t)size, "%s: read back 0x%0*X, expected 0x%0*X (written)", what, (int)width,
                               (unsigned)c->got, (int)width, (unsigned)r->value);
            } else if (c->fail == CRANE_SDO_FAIL_PROTOCOL) {
                (void)snprintf(buf, (size_t)size, "%s: response not a CiA 301 expedited answer to it", what);
            } else {
                (void)snprintf(buf, (size_t)size, "%s: could not be sent", what);
            }
        }
    }
}
