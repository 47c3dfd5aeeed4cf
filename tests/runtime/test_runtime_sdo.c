/*
 * cmocka tests of the SDO client (sdo_client.h) and of the NMT master's SDO configuration step at
 * boot (nmt_master.h, CONFIGURE), over the CAN port's memory double.
 *
 * The other side is a small SDO server written here from CiA 301 alone (7.2.4.3: the command byte
 * ccs/scs, n, e, s bits; multiplexer index LE + sub-index; abort 0x80 with a 32-bit code): it keeps
 * what was downloaded and answers uploads from it, so a plan that writes and reads back passes only
 * if the client's frames are CiA 301 ones. Faults: an abort on one object, silence (timeout), a
 * changed read-back value (mismatch), wrong answers (protocol).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "cranecan/can_port_mem.h"
#include "craneruntime/canmap.h"
#include "craneruntime/nmt_master.h"
#include "craneruntime/sdo_client.h"

#define MS 1000000LL
#define TIMEOUT_S 0.05
#define TIMEOUT_NS (50 * MS)
#define OD_MAX 512U

static crane_can_port_t port;
static crane_sdo_client_t cl;
static crane_nmt_master_t nmt;

/* ------------------------------------------------------------------ the test's SDO server */
typedef struct {
    uint8_t node;
    uint16_t index;
    uint8_t sub;
    uint8_t size;
    uint32_t value;
} od_entry_t;

static od_entry_t od[OD_MAX];
static uint32_t n_od;
static uint32_t abort_node, abort_index, abort_sub, abort_code; /* abort a download of this object */
static uint32_t corrupt_node, corrupt_index, corrupt_sub;       /* read back a changed value */
static uint32_t silent_node;                                    /* never answers */
static uint32_t downloads, uploads;

static void server_reset(void)
{
    n_od = 0U;
    abort_node = corrupt_node = silent_node = 0U;
    downloads = uploads = 0U;
}

static od_entry_t *od_find(uint8_t node, uint16_t index, uint8_t sub, bool create)
{
    od_entry_t *e = NULL;
    for (uint32_t i = 0U; (i < n_od) && (e == NULL); i++) {
        if ((od[i].node == node) && (od[i].index == index) && (od[i].sub == sub)) {
            e = &od[i];
        }
    }
    if ((e == NULL) && create) {
        assert_true(n_od < OD_MAX);
        e = &od[n_od++];
        e->node = node;
        e->index = index;
        e->sub = sub;
    }
    return e;
}

static crane_can_frame_t answer(uint8_t node, const crane_can_frame_t *rq)
{
    crane_can_frame_t r;
    const uint16_t index = (uint16_t)(rq->data[1] | (rq->data[2] << 8));
    const uint8_t sub = rq->data[3];
    (void)memset(&r, 0, sizeof(r));
    r.id = 0x580U + node;
    r.dlc = 8U;
    r.data[1] = rq->data[1];
    r.data[2] = rq->data[2];
    r.data[3] = sub;
    if ((rq->data[0] & 0xE0U) == 0x20U) { /* initiate download, expedited with size (CiA 301) */
        const uint32_t size = 4U - ((rq->data[0] >> 2) & 3U);
        assert_int_equal(rq->data[0] & 0x03U, 0x03U);
        downloads++;
        if ((abort_node == node) && (abort_index == index) && (abort_sub == sub)) {
            r.data[0] = 0x80U;
            r.data[4] = (uint8_t)abort_code;
            r.data[5] = (uint8_t)(abort_code >> 8);
            r.data[6] = (uint8_t)(abort_code >> 16);
            r.data[7] = (uint8_t)(abort_code >> 24);
        } else {
            od_entry_t *e = od_find(node, index, sub, true);
            e->size = (uint8_t)size;
            e->value = 0U;
            for (uint32_t k = 0U; (k < size) && (k < 4U); k++) {
                e->value |= (uint32_t)rq->data[4U + k] << (8U * k);
            }
            r.data[0] = 0x60U;
        }
    } else {
        const od_entry_t *e = od_find(node, index, sub, false);
        assert_int_equal(rq->data[0], 0x40U); /* initiate upload */
        uploads++;
        if (e == NULL) {
            r.data[0] = 0x80U;
            r.data[6] = 0x02U; /* 0x06020000 object does not exist */
            r.data[7] = 0x06U;
        } else {
            uint32_t v = e->value;
            if ((corrupt_node == node) && (corrupt_index == index) && (corrupt_sub == sub)) {
                v ^= 1U;
            }
            r.data[0] = (uint8_t)(0x43U | ((4U - e->size) << 2)); /* expedited, size indicated */
            for (uint32_t k = 0U; (k < e->size) && (k < 4U); k++) {
                r.data[4U + k] = (uint8_t)(v >> (8U * k));
            }
        }
    }
    return r;
}

/* Answers every request on the bus; returns how many were answered (silent nodes' not). */
static uint32_t serve(void (*deliver)(const crane_can_frame_t *))
{
    crane_can_frame_t f;
    uint32_t n = 0U;
    while (crane_can_port_mem_take_tx(&port, &f) == CRANE_CAN_OK) {
        if ((f.id > 0x600U) && (f.id < 0x680U) && ((f.id - 0x600U) != silent_node)) {
            const crane_can_frame_t r = answer((uint8_t)(f.id - 0x600U), &f);
            deliver(&r);
            n++;
        }
    }
    return n;
}

static void to_client(const crane_can_frame_t *f)
{
    crane_sdo_frame(&cl, f);
}

static void to_master(const crane_can_frame_t *f)
{
    crane_nmt_boot_frame(&nmt, f);
}

static void open_port(void)
{
    assert_int_equal(crane_can_port_open_memory(&port, NULL, 0U), CRANE_CAN_OK);
    server_reset();
}

static crane_can_frame_t take(void)
{
    crane_can_frame_t f;
    assert_int_equal(crane_can_port_mem_take_tx(&port, &f), CRANE_CAN_OK);
    return f;
}

static crane_can_frame_t response(uint8_t node, uint8_t cmd, uint16_t index, uint8_t sub, uint32_t v)
{
    crane_can_frame_t f;
    (void)memset(&f, 0, sizeof(f));
    f.id = 0x580U + node;
    f.dlc = 8U;
    f.data[0] = cmd;
    f.data[1] = (uint8_t)index;
    f.data[2] = (uint8_t)(index >> 8);
    f.data[3] = sub;
    f.data[4] = (uint8_t)v;
    f.data[5] = (uint8_t)(v >> 8);
    f.data[6] = (uint8_t)(v >> 16);
    f.data[7] = (uint8_t)(v >> 24);
    return f;
}

/* ------------------------------------------------------------------ the client alone */
static void test_abort_names(void **state)
{
    (void)state;
    assert_string_equal(crane_sdo_abort_name(0x06010002U), "attempt to write a read only object");
    assert_string_equal(crane_sdo_abort_name(0x06020000U), "object does not exist in the object dictionary");
    assert_string_equal(crane_sdo_abort_name(0x05040000U), "SDO protocol timed out");
    assert_string_equal(crane_sdo_abort_name(0x08000024U), "no data available");
    assert_string_equal(crane_sdo_abort_name(0x12345678U), "unknown abort code");
}

static void test_init_and_add_checks(void **state)
{
    (void)state;
    open_port();
    assert_int_equal(crane_sdo_init(NULL, &port, 2U, TIMEOUT_S), CRANE_RT_E_NULL);
    assert_int_equal(crane_sdo_init(&cl, NULL, 2U, TIMEOUT_S), CRANE_RT_E_NULL);
    assert_int_equal(crane_sdo_init(&cl, &port, 0U, TIMEOUT_S), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_sdo_init(&cl, &port, 128U, TIMEOUT_S), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_sdo_init(&cl, &port, 2U, 0.0), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_sdo_init(&cl, &port, 2U, 61.0), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_sdo_init(&cl, &port, 2U, (double)NAN), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_sdo_init(&cl, &port, 2U, TIMEOUT_S), CRANE_RT_OK);
    assert_int_equal(crane_sdo_step(&cl, 0), CRANE_SDO_IDLE); /* nothing planned: nothing sent */
    assert_int_not_equal(crane_can_port_mem_take_tx(&port, &(crane_can_frame_t){0}), CRANE_CAN_OK);
    assert_int_equal(crane_sdo_add(NULL, false, 0x1017U, 0U, 2U, 1U), CRANE_RT_E_NULL);
    assert_int_equal(crane_sdo_add(&cl, false, 0x1017U, 0U, 0U, 0U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_sdo_add(&cl, false, 0x1017U, 0U, 5U, 0U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_sdo_add(&cl, false, 0x1017U, 0U, 2U, 0x10000U), CRANE_RT_E_CONFIG); /* > 16 bit */
    assert_int_equal(crane_sdo_add(&cl, false, 0x1017U, 0U, 1U, 0x100U), CRANE_RT_E_CONFIG);
    for (uint32_t i = 0U; i < CRANE_SDO_PLAN_MAX; i++) {
        assert_int_equal(crane_sdo_add(&cl, true, 0x1017U, 0U, 2U, 0xFFFFU), CRANE_RT_OK);
    }
    assert_int_equal(crane_sdo_add(&cl, true, 0x1017U, 0U, 2U, 1U), CRANE_RT_E_CONFIG); /* full */
    assert_int_equal(crane_sdo_plan_node(NULL, false), CRANE_RT_E_NULL);
    assert_int_equal(crane_sdo_step(NULL, 0), CRANE_SDO_FAILED);
    crane_sdo_frame(NULL, NULL);
    assert_int_equal(crane_sdo_init(&cl, &port, 1U, TIMEOUT_S), CRANE_RT_OK);
    assert_int_equal(crane_sdo_plan_node(&cl, false), CRANE_RT_E_CONFIG); /* the controller: no configuration */
    assert_int_equal(crane_sdo_plan_node(&cl, true), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_sdo_init(&cl, &port, 99U, TIMEOUT_S), CRANE_RT_OK);
    assert_int_equal(crane_sdo_plan_node(&cl, false), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_sdo_plan_node(&cl, true), CRANE_RT_E_CONFIG);
}

static void test_download_then_upload_success_wire_format(void **state)
{
    (void)state;
    crane_can_frame_t f;
    char buf[160];
    open_port();
    assert_int_equal(crane_sdo_init(&cl, &port, 5U, TIMEOUT_S), CRANE_RT_OK);
    assert_int_equal(crane_sdo_add(&cl, false, 0x1017U, 0U, 2U, 100U), CRANE_RT_OK);
    assert_int_equal(crane_sdo_add(&cl, false, 0x1800U, 1U, 4U, 0xC0000185U), CRANE_RT_OK);
    assert_int_equal(crane_sdo_add(&cl, false, 0x1800U, 2U, 1U, 5U), CRANE_RT_OK);
    assert_int_equal(crane_sdo_add(&cl, true, 0x1017U, 0U, 2U, 100U), CRANE_RT_OK);
    assert_int_equal(crane_sdo_step(&cl, 0), CRANE_SDO_BUSY);
    f = take();
    /* CiA 301: 0x600+n, ccs 1, n = 2 unused bytes, e = 1, s = 1: 0x2B; index LE, sub, data LE */
    assert_int_equal(f.id, 0x605U);
    assert_int_equal(f.dlc, 8U);
    assert_int_equal(f.data[0], 0x2BU);
    assert_int_equal(f.data[1], 0x17U);
    assert_int_equal(f.data[2], 0x10U);
    assert_int_equal(f.data[3], 0x00U);
    assert_int_equal(f.data[4], 100U);
    assert_int_equal(f.data[5], 0U);
    assert_int_equal(crane_sdo_step(&cl, 1 * MS), CRANE_SDO_BUSY); /* one request at a time */
    assert_int_not_equal(crane_can_port_mem_take_tx(&port, &f), CRANE_CAN_OK);
    {
        const crane_can_frame_t other = response(6U, 0x60U, 0x1017U, 0U, 0U); /* another node's server */
        crane_sdo_frame(&cl, &other);
        assert_int_equal(cl.next, 0U);
    }
    {
        const crane_can_frame_t r = answer(5U, &(crane_can_frame_t){.id = 0x605U, .dlc = 8U,
                                                                     .data = {0x2BU, 0x17U, 0x10U, 0U, 100U}});
        crane_sdo_frame(&cl, &r);
        crane_sdo_frame(&cl, &r); /* a duplicate while nothing is outstanding: ignored */
    }
    assert_int_equal(cl.next, 1U);
    assert_int_equal(crane_sdo_step(&cl, 2 * MS), CRANE_SDO_BUSY);
    f = take();
    assert_int_equal(f.data[0], 0x23U); /* 4 bytes */
    assert_int_equal(f.data[7], 0xC0U);
    crane_sdo_frame(&cl, &(crane_can_frame_t){0}); /* not an SDO response: ignored */
    {
        const crane_can_frame_t r = answer(5U, &f);
        crane_sdo_frame(&cl, &r);
    }
    assert_int_equal(crane_sdo_step(&cl, 3 * MS), CRANE_SDO_BUSY);
    f = take();
    assert_int_equal(f.data[0], 0x2FU); /* 1 byte */
    {
        const crane_can_frame_t r = answer(5U, &f);
        crane_sdo_frame(&cl, &r);
    }
    assert_int_equal(crane_sdo_step(&cl, 4 * MS), CRANE_SDO_BUSY);
    f = take();
    assert_int_equal(f.data[0], 0x40U); /* initiate upload */
    assert_int_equal(f.data[1], 0x17U);
    {
        const crane_can_frame_t r = answer(5U, &f);
        crane_sdo_frame(&cl, &r);
    }
    assert_int_equal(crane_sdo_step(&cl, 5 * MS), CRANE_SDO_DONE);
    assert_int_equal(cl.requests, 4U);
    assert_int_equal(cl.responses, 4U);
    assert_int_equal(crane_sdo_add(&cl, true, 0x1017U, 0U, 2U, 1U), CRANE_RT_E_CONFIG); /* DONE is final */
    crane_sdo_fail_text(&cl, buf, (uint32_t)sizeof(buf));
    assert_string_equal(buf, "none");
}

static void test_abort_names_node_object_and_code(void **state)
{
    (void)state;
    char buf[200];
    open_port();
    abort_node = 2U;
    abort_index = 0x1600U;
    abort_sub = 1U;
    abort_code = 0x06010002U;
    assert_int_equal(crane_sdo_init(&cl, &port, 2U, TIMEOUT_S), CRANE_RT_OK);
    assert_int_equal(crane_sdo_add(&cl, false, 0x1600U, 0U, 1U, 0U), CRANE_RT_OK);
    assert_int_equal(crane_sdo_add(&cl, false, 0x1600U, 1U, 4U, 0x20070108U), CRANE_RT_OK);
    assert_int_equal(crane_sdo_add(&cl, false, 0x1600U, 0U, 1U, 1U), CRANE_RT_OK);
    for (int64_t t = 0; (t < 10) && (cl.state == CRANE_SDO_BUSY); t++) {
        (void)crane_sdo_step(&cl, t * MS);
        (void)serve(to_client);
    }
    assert_int_equal(cl.state, CRANE_SDO_FAILED);
    assert_int_equal(cl.fail, CRANE_SDO_FAIL_ABORT);
    assert_int_equal(cl.next, 1U);
    assert_int_equal(cl.abort_code, 0x06010002U);
    assert_int_equal(downloads, 2U); /* nothing after the abort */
    assert_int_equal(crane_sdo_step(&cl, 20 * MS), CRANE_SDO_FAILED);
    assert_int_not_equal(crane_can_port_mem_take_tx(&port, &(crane_can_frame_t){0}), CRANE_CAN_OK);
    crane_sdo_fail_text(&cl, buf, (uint32_t)sizeof(buf));
    assert_string_equal(buf, "download 0x1600:01 = 0x20070108: aborted by the node, 0x06010002 "
                             "(attempt to write a read only object)");
}

static void test_timeout_is_bounded_and_aborts_the_transfer(void **state)
{
    (void)state;
    crane_can_frame_t f;
    char buf[200];
    open_port();
    assert_int_equal(crane_sdo_init(&cl, &port, 6U, TIMEOUT_S), CRANE_RT_OK);
    assert_int_equal(crane_sdo_add(&cl, true, 0x1A00U, 0U, 1U, 8U), CRANE_RT_OK);
    assert_int_equal(crane_sdo_step(&cl, 7 * MS), CRANE_SDO_BUSY);
    (void)take();
    assert_int_equal(crane_sdo_step(&cl, 7 * MS + TIMEOUT_NS), CRANE_SDO_BUSY); /* at the bound: waits */
    assert_int_equal(crane_sdo_step(&cl, 7 * MS + TIMEOUT_NS + 1), CRANE_SDO_FAILED);
    assert_int_equal(cl.fail, CRANE_SDO_FAIL_TIMEOUT);
    f = take(); /* CiA 301: the client aborts the transfer, 0x05040000 SDO protocol timed out */
    assert_int_equal(f.id, 0x606U);
    assert_int_equal(f.data[0], 0x80U);
    assert_int_equal(f.data[1], 0x00U);
    assert_int_equal(f.data[2], 0x1AU);
    assert_int_equal(f.data[4] | (f.data[5] << 8) | (f.data[6] << 16) | (f.data[7] << 24), 0x05040000);
    {
        const crane_can_frame_t late = response(6U, 0x4FU, 0x1A00U, 0U, 8U); /* too late: final */
        crane_sdo_frame(&cl, &late);
    }
    assert_int_equal(cl.state, CRANE_SDO_FAILED);
    crane_sdo_fail_text(&cl, buf, (uint32_t)sizeof(buf));
    assert_string_equal(buf, "upload 0x1A00:00: no response within sdo_timeout = 0.05 s");
}

static void test_readback_mismatch(void **state)
{
    (void)state;
    char buf[200];
    open_port();
    corrupt_node = 4U;
    corrupt_index = 0x1801U;
    corrupt_sub = 2U;
    assert_int_equal(crane_sdo_init(&cl, &port, 4U, TIMEOUT_S), CRANE_RT_OK);
    assert_int_equal(crane_sdo_add(&cl, false, 0x1801U, 2U, 1U, 5U), CRANE_RT_OK);
    assert_int_equal(crane_sdo_add(&cl, true, 0x1801U, 2U, 1U, 5U), CRANE_RT_OK);
    for (int64_t t = 0; (t < 10) && (cl.state == CRANE_SDO_BUSY); t++) {
        (void)crane_sdo_step(&cl, t * MS);
        (void)serve(to_client);
    }
    assert_int_equal(cl.state, CRANE_SDO_FAILED);
    assert_int_equal(cl.fail, CRANE_SDO_FAIL_MISMATCH);
    assert_int_equal(cl.got, 4U);
    crane_sdo_fail_text(&cl, buf, (uint32_t)sizeof(buf));
    assert_string_equal(buf, "upload 0x1801:02: read back 0x04, expected 0x05 (written)");
}

/* One request and one wrong answer: each protocol violation fails the plan. */
static void protocol_case(bool upload, const crane_can_frame_t *r, crane_sdo_fail_t expect)
{
    open_port();
    assert_int_equal(crane_sdo_init(&cl, &port, 3U, TIMEOUT_S), CRANE_RT_OK);
    assert_int_equal(crane_sdo_add(&cl, upload, 0x1400U, 1U, 4U, 0x203U), CRANE_RT_OK);
    assert_int_equal(crane_sdo_step(&cl, 0), CRANE_SDO_BUSY);
    crane_sdo_frame(&cl, r);
    assert_int_equal(cl.state, CRANE_SDO_FAILED);
    assert_int_equal(cl.fail, expect);
}

static void test_protocol_errors(void **state)
{
    (void)state;
    char buf[200];
    crane_can_frame_t r = response(3U, 0x60U, 0x1401U, 1U, 0U);
    protocol_case(false, &r, CRANE_SDO_FAIL_PROTOCOL); /* another object */
    r = response(3U, 0x60U, 0x1400U, 2U, 0U);
    protocol_case(false, &r, CRANE_SDO_FAIL_PROTOCOL); /* another sub-index */
    r = response(3U, 0x43U, 0x1400U, 1U, 0x203U);
    protocol_case(false, &r, CRANE_SDO_FAIL_PROTOCOL); /* an upload answer to a download */
    r = response(3U, 0x60U, 0x1400U, 1U, 0U);
    protocol_case(true, &r, CRANE_SDO_FAIL_PROTOCOL); /* a download answer to an upload */
    r = response(3U, 0x41U, 0x1400U, 1U, 4U);
    protocol_case(true, &r, CRANE_SDO_FAIL_PROTOCOL); /* segmented upload */
    r = response(3U, 0x4BU, 0x1400U, 1U, 0x203U);
    protocol_case(true, &r, CRANE_SDO_FAIL_PROTOCOL); /* 2 bytes for a 4-byte object */
    crane_sdo_fail_text(&cl, buf, (uint32_t)sizeof(buf));
    assert_string_equal(buf, "upload 0x1400:01: response not a CiA 301 expedited answer to it");
    r = response(3U, 0x43U, 0x1400U, 1U, 0x203U);
    r.dlc = 4U;
    protocol_case(true, &r, CRANE_SDO_FAIL_PROTOCOL); /* short frame */
    /* e = 1, s = 0: size not indicated, the 4 data bytes are the value */
    r = response(3U, 0x42U, 0x1400U, 1U, 0x203U);
    open_port();
    assert_int_equal(crane_sdo_init(&cl, &port, 3U, TIMEOUT_S), CRANE_RT_OK);
    assert_int_equal(crane_sdo_add(&cl, true, 0x1400U, 1U, 4U, 0x203U), CRANE_RT_OK);
    assert_int_equal(crane_sdo_step(&cl, 0), CRANE_SDO_BUSY);
    crane_sdo_frame(&cl, &r);
    assert_int_equal(cl.state, CRANE_SDO_DONE);
    /* a send refused by the port */
    open_port();
    assert_int_equal(crane_can_port_mem_set_tx_capacity(&port, 1U), CRANE_CAN_OK);
    assert_int_equal(crane_can_port_send(&port, &r), CRANE_CAN_OK); /* the queue is full now */
    assert_int_equal(crane_sdo_init(&cl, &port, 3U, TIMEOUT_S), CRANE_RT_OK);
    assert_int_equal(crane_sdo_add(&cl, false, 0x1400U, 1U, 4U, 0x203U), CRANE_RT_OK);
    assert_int_equal(crane_sdo_step(&cl, 0), CRANE_SDO_FAILED);
    assert_int_equal(cl.fail, CRANE_SDO_FAIL_IO);
    crane_sdo_fail_text(&cl, buf, (uint32_t)sizeof(buf));
    assert_string_equal(buf, "download 0x1400:01 = 0x00000203: could not be sent");
    crane_sdo_fail_text(NULL, buf, (uint32_t)sizeof(buf));
    assert_string_equal(buf, "none");
    crane_sdo_fail_text(&cl, NULL, 8U);
    buf[4] = 'X';
    crane_sdo_fail_text(&cl, buf, 4U);
    assert_int_equal(strlen(buf), 3U);
    assert_int_equal(buf[4], 'X');
}

/* The generated plan of a node, checked for CiA 301's order, not against a copy of it; in both
 * bus profiles (cia402: the tables of can/eds/cia402/). */
static void plan_of_every_node_follows_cia301(bool cia402)
{
    const uint32_t n_nodes = cia402 ? CRANE_SDO_CFG402_NODES : CRANE_SDO_CFG_NODES;
    open_port();
    assert_true(n_nodes >= 5U);
    for (uint32_t i = 0U; i < n_nodes; i++) {
        const crane_sdo_cfg_node_t *nd = cia402 ? &crane_sdo_cfg402_node[i] : &crane_sdo_cfg_node[i];
        uint32_t writes = 0U;
        uint32_t reads = 0U;
        bool reading = false;
        assert_int_equal(crane_sdo_init(&cl, &port, nd->node_id, TIMEOUT_S), CRANE_RT_OK);
        assert_int_equal(crane_sdo_plan_node(&cl, cia402), CRANE_RT_OK);
        for (uint32_t k = 0U; k < cl.n; k++) {
            const crane_sdo_request_t *r = &cl.plan[k];
            const bool comm = ((r->index & 0xFE00U) == 0x1400U) || ((r->index & 0xFE00U) == 0x1800U);
            const bool map = ((r->index & 0xFE00U) == 0x1600U) || ((r->index & 0xFE00U) == 0x1A00U);
            assert_true(comm || map || (r->index == 0x1017U));
            if (r->upload) {
                reading = true;
                reads++;
            } else {
                assert_false(reading); /* every write before the first read-back */
                writes++;
            }
            if (!r->upload && map) {
                /* mapping written only while its PDO is disabled: the last write of its COB-ID
                 * before this one has bit 31, and entries only while the count is 0 */
                int32_t j = (int32_t)k - 1;
                while ((j >= 0) && !((cl.plan[j].index == (uint16_t)(r->index - 0x200U)) && (cl.plan[j].sub == 1U))) {
                    j--;
                }
                assert_true(j >= 0);
                assert_true((cl.plan[j].value & 0x80000000U) != 0U);
                if (r->sub != 0U) {
                    assert_true((cl.plan[k - r->sub].index == r->index) && (cl.plan[k - r->sub].sub == 0U) &&
                                (cl.plan[k - r->sub].value == 0U));
                }
            }
            if (r->upload) {
                /* each read-back expects the last value written to that object */
                int32_t j = (int32_t)k - 1;
                while ((j >= 0) && (cl.plan[j].upload || (cl.plan[j].index != r->index) || (cl.plan[j].sub != r->sub))) {
                    j--;
                }
                assert_true(j >= 0);
                assert_int_equal(cl.plan[j].value, r->value);
                assert_int_equal(cl.plan[j].size, r->size);
            }
            if (!r->upload && comm && (r->sub == 1U)) {
                assert_true(((r->value & 0x7FFU) > 0x180U) && ((r->value & 0x7FFU) < 0x580U)); /* a PDO COB-ID */
            }
        }
        assert_true(cl.n <= CRANE_SDO_PLAN_MAX);
        assert_int_equal(cl.plan[cl.n - 1U].index, 0x1017U);
        assert_int_equal(cl.plan[cl.n - 1U].value, nd->heartbeat_ms);
        assert_true(reads > 0U);
        assert_true(writes > reads); /* the disable and the count 0 are not read back */
        /* against the server: the whole plan passes */
        server_reset();
        for (int64_t t = 0; (t < 1000) && (cl.state == CRANE_SDO_BUSY); t++) {
            (void)crane_sdo_step(&cl, t * MS);
            (void)serve(to_client);
        }
        assert_int_equal(cl.state, CRANE_SDO_DONE);
        assert_int_equal(downloads, writes);
        assert_int_equal(uploads, reads);
        /* every PDO valid at the end (bit 31 clear) */
        for (uint32_t o = 0U; o < n_od; o++) {
            if ((od[o].sub == 1U) && (((od[o].index & 0xFE00U) == 0x1400U) || ((od[o].index & 0xFE00U) == 0x1800U))) {
                assert_true((od[o].value & 0x80000000U) == 0U);
            }
        }
    }
}

static void test_plan_of_every_node_follows_cia301(void **state)
{
    (void)state;
    plan_of_every_node_follows_cia301(false);
    plan_of_every_node_follows_cia301(true);
}

/* The mapping entries (index << 16 | sub << 8 | bits) a node's plan writes, into ents; their count. */
static uint32_t plan_map_entries(uint8_t node, bool cia402, uint32_t *ents, uint32_t cap)
{
    uint32_t n = 0U;
    assert_int_equal(crane_sdo_init(&cl, &port, node, TIMEOUT_S), CRANE_RT_OK);
    assert_int_equal(crane_sdo_plan_node(&cl, cia402), CRANE_RT_OK);
    for (uint32_t k = 0U; k < cl.n; k++) {
        const crane_sdo_request_t *r = &cl.plan[k];
        const bool map = ((r->index & 0xFE00U) == 0x1600U) || ((r->index & 0xFE00U) == 0x1A00U);
        if (!r->upload && map && (r->sub != 0U) && (n < cap)) {
            ents[n++] = r->value;
        }
    }
    return n;
}

/* profile = cia402 + sdo_config = on: a CiA 402 drive gets the CiA 402 maps (controlword 0x6040,
 * statusword 0x6041, the target and actual objects), never the native 0x2000+ records; the rope
 * sensor (no drive) the same maps in both profiles. */
static void test_cia402_plan_writes_cia402_maps_to_the_drives(void **state)
{
    (void)state;
    static const uint8_t drives[] = {CRANE_NODE_TROLLEY, CRANE_NODE_SLEW, CRANE_NODE_LUFF, CRANE_NODE_HOIST};
    uint32_t e402[CRANE_SDO_PLAN_MAX];
    uint32_t enat[CRANE_SDO_PLAN_MAX];
    open_port();
    for (uint32_t d = 0U; d < (uint32_t)(sizeof(drives) / sizeof(drives[0])); d++) {
        const uint32_t n402 = plan_map_entries(drives[d], true, e402, CRANE_SDO_PLAN_MAX);
        const uint32_t nnat = plan_map_entries(drives[d], false, enat, CRANE_SDO_PLAN_MAX);
        bool controlword = false;
        bool statusword = false;
        bool native_record = false;
        assert_true(n402 > 0U);
        for (uint32_t k = 0U; k < n402; k++) {
            const uint32_t index = e402[k] >> 16U;
            assert_true((index < 0x0008U) || ((index >= 0x6000U) && (index < 0x6800U))); /* dummy or CiA 402 */
            controlword = controlword || (e402[k] == 0x60400010U);
            statusword = statusword || (e402[k] == 0x60410010U);
        }
        assert_true(controlword && statusword);
        for (uint32_t k = 0U; k < nnat; k++) {
            native_record = native_record || (((enat[k] >> 16U) >= 0x2000U) && ((enat[k] >> 16U) < 0x6000U));
        }
        assert_true(native_record); /* the native plan is the other one: the choice matters */
    }
    {
        const uint32_t n402 = plan_map_entries(CRANE_NODE_ROPESENS, true, e402, CRANE_SDO_PLAN_MAX);
        bool any_rope = false;
        for (uint32_t k = 0U; k < n402; k++) {
            assert_true((e402[k] >> 16U) < 0x6000U); /* no CiA 402 object on the rope sensor */
            any_rope = any_rope || ((e402[k] >> 16U) >= 0x2000U);
        }
        assert_true(any_rope);
    }
}

/* ------------------------------------------------------------------ the NMT master's CONFIGURE step */
static void feed_hb(uint32_t node, uint8_t st)
{
    crane_can_frame_t f;
    (void)memset(&f, 0, sizeof(f));
    f.id = 0x700U + node;
    f.dlc = 1U;
    f.data[0] = st;
    crane_nmt_boot_frame(&nmt, &f);
}

static void boot_to_configure(bool emcy)
{
    crane_can_frame_t f;
    open_port();
    assert_int_equal(crane_nmt_init(&nmt, &port, &crane_rt_machine_bridge, 0.5, 5U), CRANE_RT_OK);
    assert_int_equal(crane_nmt_set_sdo(&nmt, true, TIMEOUT_S, emcy), CRANE_RT_OK);
    assert_int_equal(crane_nmt_boot_step(&nmt, 0), CRANE_NMT_BOOT_WAIT_BOOTUP);
    f = take(); /* our boot-up */
    assert_int_equal(f.id, 0x701U);
    f = take(); /* reset communication */
    assert_int_equal(f.id, 0x000U);
    assert_int_equal(f.data[0], 0x82U);
    feed_hb(CRANE_NODE_TROLLEY, 0x00U);
    feed_hb(CRANE_NODE_HOIST, 0x00U);
    assert_int_equal(crane_nmt_boot_step(&nmt, 1 * MS), CRANE_NMT_BOOT_WAIT_BOOTUP);
    feed_hb(CRANE_NODE_ROPESENS, 0x00U);
    assert_int_equal(crane_nmt_boot_step(&nmt, 2 * MS), CRANE_NMT_BOOT_CONFIGURE);
}

/* crane_nmt_set_sdo_cia402: the NMT master's CONFIGURE step writes the cia402 maps (a download of
 * 0x60400010, the controlword entry, to the trolley) and still completes against the server. */
static void test_master_cia402_profile_writes_cia402_maps(void **state)
{
    (void)state;
    crane_can_frame_t f;
    int64_t t = 2 * MS;
    bool controlword = false;
    assert_int_equal(crane_nmt_set_sdo_cia402(NULL, true), CRANE_RT_E_NULL);
    open_port();
    assert_int_equal(crane_nmt_init(&nmt, &port, &crane_rt_machine_bridge, 0.5, 5U), CRANE_RT_OK);
    assert_false(nmt.sdo_cia402); /* native after init */
    assert_int_equal(crane_nmt_set_sdo(&nmt, true, TIMEOUT_S, false), CRANE_RT_OK);
    assert_int_equal(crane_nmt_set_sdo_cia402(&nmt, true), CRANE_RT_OK);
    while (crane_can_port_mem_take_tx(&port, &f) == CRANE_CAN_OK) {
    }
    assert_int_equal(crane_nmt_boot_step(&nmt, 0), CRANE_NMT_BOOT_WAIT_BOOTUP);
    feed_hb(CRANE_NODE_TROLLEY, 0x00U);
    feed_hb(CRANE_NODE_HOIST, 0x00U);
    feed_hb(CRANE_NODE_ROPESENS, 0x00U);
    assert_int_equal(crane_nmt_boot_step(&nmt, 1 * MS), CRANE_NMT_BOOT_CONFIGURE);
    while (crane_nmt_boot_step(&nmt, t) == CRANE_NMT_BOOT_CONFIGURE) {
        crane_can_frame_t g;
        while (crane_can_port_mem_take_tx(&port, &g) == CRANE_CAN_OK) {
            if ((g.id > 0x600U) && (g.id < 0x680U)) {
                const uint32_t v = (uint32_t)g.data[4] | ((uint32_t)g.data[5] << 8U) | ((uint32_t)g.data[6] << 16U) |
                                   ((uint32_t)g.data[7] << 24U);
                controlword = controlword || ((g.id == (0x600U + CRANE_NODE_TROLLEY)) && (g.data[0] == 0x23U) &&
                                              (v == 0x60400010U));
                const crane_can_frame_t r = answer((uint8_t)(g.id - 0x600U), &g);
                crane_nmt_boot_frame(&nmt, &r);
            }
        }
        t += MS;
        assert_true(t < 2000 * MS);
    }
    assert_int_equal(nmt.boot, CRANE_NMT_BOOT_WAIT_OPERATIONAL);
    assert_true(controlword);
}

static void test_master_configures_every_node_then_starts(void **state)
{
    (void)state;
    crane_can_frame_t f;
    int64_t t = 2 * MS;
    bool seen[128] = {false};
    boot_to_configure(true);
    /* the first request of each expected node is on the bus at once, and nothing else */
    while (crane_can_port_mem_take_tx(&port, &f) == CRANE_CAN_OK) {
        assert_true((f.id > 0x600U) && (f.id < 0x680U));
        seen[f.id - 0x600U] = true;
        const crane_can_frame_t r = answer((uint8_t)(f.id - 0x600U), &f);
        crane_nmt_boot_frame(&nmt, &r);
    }
    assert_true(seen[CRANE_NODE_TROLLEY] && seen[CRANE_NODE_HOIST] && seen[CRANE_NODE_ROPESENS]);
    assert_false(seen[CRANE_NODE_SLEW] || seen[CRANE_NODE_LUFF]); /* not nodes of the bridge */
    feed_hb(CRANE_NODE_TROLLEY, 0x05U); /* an autostart node's heartbeat before our start does not count */
    while (crane_nmt_boot_step(&nmt, t) == CRANE_NMT_BOOT_CONFIGURE) {
        /* any other frame in CONFIGURE is an SDO request: no start before every node is done */
        crane_can_frame_t g;
        while (crane_can_port_mem_take_tx(&port, &g) == CRANE_CAN_OK) {
            assert_true((g.id > 0x600U) && (g.id < 0x680U));
            const crane_can_frame_t r = answer((uint8_t)(g.id - 0x600U), &g);
            crane_nmt_boot_frame(&nmt, &r);
        }
        t += MS;
        assert_true(t < 2000 * MS);
    }
    assert_int_equal(nmt.boot, CRANE_NMT_BOOT_WAIT_OPERATIONAL);
    for (uint32_t a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        if (nmt.expected[a]) {
            assert_int_equal(nmt.sdo[a].state, CRANE_SDO_DONE);
            assert_int_equal(nmt.sdo[a].responses, nmt.sdo[a].n);
        }
    }
    f = take();
    assert_int_equal(f.id, 0x000U);
    assert_int_equal(f.data[0], CRANE_NMT_CMD_START);
    assert_false(nmt.operational[CRANE_AXIS_TROLLEY]);
    feed_hb(CRANE_NODE_TROLLEY, 0x05U);
    feed_hb(CRANE_NODE_HOIST, 0x05U);
    feed_hb(CRANE_NODE_ROPESENS, 0x05U);
    assert_int_equal(crane_nmt_boot_step(&nmt, t + MS), CRANE_NMT_BOOT_DONE);
    assert_int_equal(nmt.emcy_sent, 0U);
}

/* Runs CONFIGURE with the test server until it ends; returns the frames other than SDO seen. */
static uint32_t run_configure(crane_can_frame_t *other, uint32_t max_other)
{
    int64_t t = 2 * MS;
    uint32_t n_other = 0U;
    while (crane_nmt_boot_step(&nmt, t) == CRANE_NMT_BOOT_CONFIGURE) {
        crane_can_frame_t g;
        while (crane_can_port_mem_take_tx(&port, &g) == CRANE_CAN_OK) {
            if ((g.id > 0x600U) && (g.id < 0x680U)) {
                if ((g.id - 0x600U) != silent_node) {
                    const crane_can_frame_t r = answer((uint8_t)(g.id - 0x600U), &g);
                    to_master(&r);
                }
            } else if (n_other < max_other) {
                other[n_other++] = g;
            } else {
                fail();
            }
        }
        t += MS;
        assert_true(t < 5000 * MS);
    }
    {
        crane_can_frame_t g;
        while (crane_can_port_mem_take_tx(&port, &g) == CRANE_CAN_OK) {
            if (!((g.id > 0x600U) && (g.id < 0x680U)) && (n_other < max_other)) {
                other[n_other++] = g;
            }
        }
    }
    return n_other;
}

static void test_master_refuses_on_abort_with_emcy(void **state)
{
    (void)state;
    crane_can_frame_t other[4];
    char text[256];
    uint32_t n;
    boot_to_configure(true); /* the first requests are out: none of them is the aborted one */
    abort_node = CRANE_NODE_HOIST;
    abort_index = 0x1A01U;
    abort_sub = 3U;
    abort_code = 0x06010002U;
    n = run_configure(other, 4U);
    assert_int_equal(nmt.boot, CRANE_NMT_BOOT_REFUSED);
    assert_int_equal(nmt.refused_in, CRANE_NMT_BOOT_CONFIGURE);
    assert_int_equal(nmt.missing_axis, CRANE_AXIS_HOIST);
    crane_nmt_refusal_text(&nmt, text, (uint32_t)sizeof(text));
    assert_non_null(strstr(text, "SDO: node 5 (hoist) configuration failed: download 0x1A01:03 = 0x"));
    assert_non_null(strstr(text, "aborted by the node, 0x06010002 (attempt to write a read only object)"));
    /* no NMT start: the only other frame is the runtime's EMCY, CiA 301 layout */
    assert_int_equal(n, 1U);
    assert_int_equal(other[0].id, 0x081U);
    assert_int_equal(other[0].dlc, 8U);
    assert_int_equal(other[0].data[0] | (other[0].data[1] << 8), CRANE_NMT_EMCY_SDO_CONFIG);
    assert_int_equal(other[0].data[2], 0x11U);                                /* generic + communication */
    assert_int_equal(other[0].data[3] | (other[0].data[4] << 8), 0x1A01);     /* the object */
    assert_int_equal(other[0].data[5], CRANE_NODE_HOIST);                     /* the node */
    assert_int_equal(other[0].data[6], 3U);                                   /* the sub-index */
    assert_int_equal(other[0].data[7], CRANE_SDO_FAIL_ABORT);
    assert_int_equal(nmt.emcy_sent, 1U);
    assert_int_equal(crane_nmt_boot_step(&nmt, 6000 * MS), CRANE_NMT_BOOT_REFUSED); /* final */
}

static void test_master_refuses_on_timeout_without_emcy(void **state)
{
    (void)state;
    crane_can_frame_t other[4];
    char text[256];
    boot_to_configure(false);
    silent_node = CRANE_NODE_ROPESENS;
    assert_int_equal(run_configure(other, 4U), 0U); /* emcy_producer off: no EMCY, and no start */
    assert_int_equal(nmt.boot, CRANE_NMT_BOOT_REFUSED);
    assert_int_equal(nmt.missing_axis, CRANE_AXIS_ROPESENS);
    crane_nmt_refusal_text(&nmt, text, (uint32_t)sizeof(text));
    assert_non_null(strstr(text, "SDO: node 6 (ropesens) configuration failed: download 0x1400:01 = 0x"));
    assert_non_null(strstr(text, "no response within sdo_timeout = 0.05 s"));
}

static void test_master_refuses_on_mismatch(void **state)
{
    (void)state;
    crane_can_frame_t other[4];
    char text[256];
    boot_to_configure(false);
    corrupt_node = CRANE_NODE_TROLLEY;
    corrupt_index = 0x1017U;
    corrupt_sub = 0U;
    (void)run_configure(other, 4U);
    assert_int_equal(nmt.boot, CRANE_NMT_BOOT_REFUSED);
    assert_int_equal(nmt.missing_axis, CRANE_AXIS_TROLLEY);
    crane_nmt_refusal_text(&nmt, text, (uint32_t)sizeof(text));
    assert_non_null(strstr(text, "SDO: node 2 (trolley) configuration failed: upload 0x1017:00: read back 0x"));
    assert_non_null(strstr(text, "(written)"));
}

static void test_master_sdo_checks_and_texts(void **state)
{
    (void)state;
    char text[256];
    crane_can_filter_t flt = crane_nmt_sdo_filter();
    for (uint32_t n = 1U; n <= 7U; n++) {
        assert_true(((0x580U + n) & flt.mask) == (flt.id & flt.mask)); /* the nodes' SDO responses */
        assert_false(((0x600U + n) & flt.mask) == (flt.id & flt.mask)); /* not the requests */
    }
    {
        crane_can_filter_t a[9];
        crane_can_filter_t b[9];
        uint32_t na = 0U;
        uint32_t nb = 0U;
        assert_int_equal(crane_canmap_filters(&crane_rt_machine_bridge, a, 8U, &na), CRANE_RT_OK);
        assert_int_equal(crane_nmt_filters(&crane_rt_machine_bridge, false, b, 9U, &nb), CRANE_RT_OK);
        assert_int_equal(nb, na); /* without SDO: the canmap's filters, nothing else */
        assert_int_equal(crane_nmt_filters(&crane_rt_machine_bridge, true, b, 9U, &nb), CRANE_RT_OK);
        assert_int_equal(nb, na + 1U);
        assert_int_equal(b[na].id, flt.id);
        assert_int_equal(b[na].mask, flt.mask);
        assert_int_equal(crane_nmt_filters(&crane_rt_machine_bridge, true, b, 1U, &nb), CRANE_RT_E_CONFIG);
        assert_int_equal(crane_nmt_filters(&crane_rt_machine_bridge, true, b, 0U, &nb), CRANE_RT_E_CONFIG);
        assert_int_equal(crane_nmt_filters(&crane_rt_machine_bridge, false, NULL, 9U, &nb), CRANE_RT_E_NULL);
        assert_int_equal(crane_nmt_filters(&crane_rt_machine_bridge, false, b, 9U, NULL), CRANE_RT_E_NULL);
    }
    assert_int_equal(crane_nmt_boot_run(NULL, true, TIMEOUT_S, false), CRANE_RT_E_NULL);
    open_port();
    assert_int_equal(crane_nmt_init(&nmt, &port, &crane_rt_machine_harbour, 0.5, 5U), CRANE_RT_OK);
    assert_int_equal(crane_nmt_boot_run(&nmt, true, 0.0, false), CRANE_RT_E_CONFIG); /* refused before any frame */
    assert_int_not_equal(crane_can_port_mem_take_tx(&port, &(crane_can_frame_t){0}), CRANE_CAN_OK);
    assert_int_equal(crane_nmt_set_sdo(NULL, true, TIMEOUT_S, false), CRANE_RT_E_NULL);
    assert_int_equal(crane_nmt_set_sdo(&nmt, true, 0.0, false), CRANE_RT_E_CONFIG);
    assert_false(nmt.sdo_on); /* off after init: the boot of before */
    crane_nmt_refusal_text(&nmt, text, (uint32_t)sizeof(text));
    assert_string_equal(text, "none");
    crane_nmt_refusal_text(NULL, text, (uint32_t)sizeof(text));
    assert_string_equal(text, "none");
    crane_nmt_refusal_text(&nmt, NULL, 4U);
    /* the NMT refusals keep their texts */
    nmt.boot = CRANE_NMT_BOOT_REFUSED;
    nmt.missing_axis = (int32_t)CRANE_AXIS_LUFF;
    nmt.refused_in = CRANE_NMT_BOOT_WAIT_BOOTUP;
    crane_nmt_refusal_text(&nmt, text, (uint32_t)sizeof(text));
    assert_string_equal(text, "NMT: node 4 (luff) sent no boot-up after reset communication within "
                              "nmt_boot_timeout = 0.5 s");
    nmt.refused_in = CRANE_NMT_BOOT_WAIT_OPERATIONAL;
    crane_nmt_refusal_text(&nmt, text, (uint32_t)sizeof(text));
    assert_non_null(strstr(text, "reported no operational state after NMT start"));
    nmt.refused_in = CRANE_NMT_BOOT_CONFIGURE; /* refused before its client ran: no table entry */
    nmt.sdo[CRANE_AXIS_LUFF].state = CRANE_SDO_IDLE;
    crane_nmt_refusal_text(&nmt, text, (uint32_t)sizeof(text));
    assert_string_equal(text, "SDO: node 4 (luff) configuration failed: no SDO configuration of this node in crane.dbc");
    nmt.missing_axis = (int32_t)CRANE_AXIS_COUNT;
    crane_nmt_refusal_text(&nmt, text, (uint32_t)sizeof(text));
    assert_string_equal(text, "none");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_abort_names),
        cmocka_unit_test(test_init_and_add_checks),
        cmocka_unit_test(test_download_then_upload_success_wire_format),
        cmocka_unit_test(test_abort_names_node_object_and_code),
        cmocka_unit_test(test_timeout_is_bounded_and_aborts_the_transfer),
        cmocka_unit_test(test_readback_mismatch),
        cmocka_unit_test(test_protocol_errors),
        cmocka_unit_test(test_plan_of_every_node_follows_cia301),
        cmocka_unit_test(test_cia402_plan_writes_cia402_maps_to_the_drives),
        cmocka_unit_test(test_master_cia402_profile_writes_cia402_maps),
        cmocka_unit_test(test_master_configures_every_node_then_starts),
        cmocka_unit_test(test_master_refuses_on_abort_with_emcy),
        cmocka_unit_test(test_master_refuses_on_timeout_without_emcy),
        cmocka_unit_test(test_master_refuses_on_mismatch),
        cmocka_unit_test(test_master_sdo_checks_and_texts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
