/* CAN port through the in-memory double: filters, bounded queues, error-frame
 * state logic, bus-off refusal; plus the argument checks of the real port. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "cranecan/can_port.h"
#include "cranecan/can_port_mem.h"

static crane_can_port_t port;

static crane_can_frame_t frame(uint32_t id, uint8_t fill)
{
    crane_can_frame_t f;
    (void)memset(&f, 0, sizeof(f));
    f.id = id;
    f.dlc = 8U;
    for (int i = 0; i < 8; i++) {
        f.data[i] = (uint8_t)(fill + i);
    }
    return f;
}

static void test_filters_and_order(void **state)
{
    (void)state;
    const crane_can_filter_t flt[2] = { { 0x180U, 0x780U }, { 0x080U, 0x7FFU } }; /* 0x180..0x1FF, SYNC */
    assert_int_equal(crane_can_port_open_memory(&port, flt, 2U), CRANE_CAN_OK);
    crane_can_frame_t f = frame(0x182U, 1U);
    assert_int_equal(crane_can_port_mem_inject(&port, &f, 100U), CRANE_CAN_OK);
    f = frame(0x202U, 2U); /* outside the filters */
    assert_int_equal(crane_can_port_mem_inject(&port, &f, 200U), CRANE_CAN_OK);
    f = frame(0x185U, 3U);
    f.remote = true; /* remote frames never pass a filter */
    assert_int_equal(crane_can_port_mem_inject(&port, &f, 250U), CRANE_CAN_OK);
    f = frame(0x080U, 4U);
    assert_int_equal(crane_can_port_mem_inject(&port, &f, 300U), CRANE_CAN_OK);
    bool readable = false;
    assert_int_equal(crane_can_port_poll(&port, 0, &readable), CRANE_CAN_OK);
    assert_true(readable);
    crane_can_frame_t got;
    uint64_t t = 0U;
    assert_int_equal(crane_can_port_receive(&port, &got, &t), CRANE_CAN_OK);
    assert_int_equal(got.id, 0x182U);
    assert_int_equal(t, 100U);
    assert_int_equal(crane_can_port_receive(&port, &got, NULL), CRANE_CAN_OK);
    assert_int_equal(got.id, 0x080U);
    assert_int_equal(crane_can_port_receive(&port, &got, &t), CRANE_CAN_ERR_AGAIN);
    assert_int_equal(crane_can_port_poll(&port, 1000, &readable), CRANE_CAN_OK);
    assert_false(readable);
    crane_can_port_counters_t c;
    assert_int_equal(crane_can_port_counters(&port, &c), CRANE_CAN_OK);
    assert_int_equal(c.rx_frames, 2U);
    assert_int_equal(c.rx_filtered, 2U);
    assert_int_equal(crane_can_port_close(&port), CRANE_CAN_OK);
}

static void test_rx_queue_bounded(void **state)
{
    (void)state;
    assert_int_equal(crane_can_port_open_memory(&port, NULL, 0U), CRANE_CAN_OK);
    crane_can_frame_t f = frame(0x182U, 0U);
    for (uint32_t i = 0U; i < CRANE_CAN_PORT_RXQ_LEN; i++) {
        assert_int_equal(crane_can_port_mem_inject(&port, &f, i), CRANE_CAN_OK);
    }
    assert_int_equal(crane_can_port_mem_inject(&port, &f, 999U), CRANE_CAN_ERR_TX_FULL);
    crane_can_port_counters_t c;
    (void)crane_can_port_counters(&port, &c);
    assert_int_equal(c.rx_dropped, 1U);
    crane_can_frame_t got;
    uint64_t t = 0U;
    for (uint32_t i = 0U; i < CRANE_CAN_PORT_RXQ_LEN; i++) {
        assert_int_equal(crane_can_port_receive(&port, &got, &t), CRANE_CAN_OK);
        assert_int_equal(t, i); /* oldest first, the dropped one is the newest */
    }
    assert_int_equal(crane_can_port_receive(&port, &got, &t), CRANE_CAN_ERR_AGAIN);
}

static void test_tx_queue_bounded(void **state)
{
    (void)state;
    assert_int_equal(crane_can_port_open_memory(&port, NULL, 0U), CRANE_CAN_OK);
    assert_int_equal(crane_can_port_mem_set_tx_capacity(&port, 2U), CRANE_CAN_OK);
    assert_int_equal(crane_can_port_mem_set_tx_capacity(&port, 0U), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_can_port_mem_set_tx_capacity(&port, CRANE_CAN_PORT_TXQ_LEN + 1U), CRANE_CAN_ERR_ARG);
    crane_can_frame_t f = frame(0x202U, 0U);
    assert_int_equal(crane_can_port_send(&port, &f), CRANE_CAN_OK);
    f.id = 0x205U;
    assert_int_equal(crane_can_port_send(&port, &f), CRANE_CAN_OK);
    assert_int_equal(crane_can_port_send(&port, &f), CRANE_CAN_ERR_TX_FULL);
    crane_can_frame_t got;
    assert_int_equal(crane_can_port_mem_take_tx(&port, &got), CRANE_CAN_OK);
    assert_int_equal(got.id, 0x202U);
    assert_int_equal(crane_can_port_mem_take_tx(&port, &got), CRANE_CAN_OK);
    assert_int_equal(got.id, 0x205U);
    assert_int_equal(crane_can_port_mem_take_tx(&port, &got), CRANE_CAN_ERR_AGAIN);
    crane_can_port_counters_t c;
    (void)crane_can_port_counters(&port, &c);
    assert_int_equal(c.tx_frames, 2U);
    assert_int_equal(c.tx_dropped, 1U);
    f.dlc = 9U;
    assert_int_equal(crane_can_port_send(&port, &f), CRANE_CAN_ERR_ARG);
    f.dlc = 8U;
    f.id = 0x800U; /* beyond 11 bits without the extended flag */
    assert_int_equal(crane_can_port_send(&port, &f), CRANE_CAN_ERR_ARG);
}

static crane_can_state_t state_of(void)
{
    crane_can_state_t s = CRANE_CAN_STATE_BUS_OFF;
    assert_int_equal(crane_can_port_state(&port, &s), CRANE_CAN_OK);
    return s;
}

static void test_error_states(void **state)
{
    (void)state;
    assert_int_equal(crane_can_port_open_memory(&port, NULL, 0U), CRANE_CAN_OK);
    uint8_t d[8] = { 0 };
    assert_int_equal(state_of(), CRANE_CAN_STATE_ERROR_ACTIVE);
    d[1] = CRANE_CAN_ERRCRTL_TX_WARNING;
    assert_int_equal(crane_can_port_mem_inject_error(&port, CRANE_CAN_ERRCLASS_CRTL, d), CRANE_CAN_OK);
    assert_int_equal(state_of(), CRANE_CAN_STATE_ERROR_WARNING);
    d[1] = CRANE_CAN_ERRCRTL_RX_PASSIVE;
    assert_int_equal(crane_can_port_mem_inject_error(&port, CRANE_CAN_ERRCLASS_CRTL, d), CRANE_CAN_OK);
    assert_int_equal(state_of(), CRANE_CAN_STATE_ERROR_PASSIVE);
    d[1] = CRANE_CAN_ERRCRTL_RX_WARNING; /* a warning report does not downgrade passive */
    assert_int_equal(crane_can_port_mem_inject_error(&port, CRANE_CAN_ERRCLASS_CRTL, d), CRANE_CAN_OK);
    assert_int_equal(state_of(), CRANE_CAN_STATE_ERROR_PASSIVE);
    d[1] = CRANE_CAN_ERRCRTL_ACTIVE;
    assert_int_equal(crane_can_port_mem_inject_error(&port, CRANE_CAN_ERRCLASS_CRTL, d), CRANE_CAN_OK);
    assert_int_equal(state_of(), CRANE_CAN_STATE_ERROR_ACTIVE);
    d[1] = 0U;
    assert_int_equal(crane_can_port_mem_inject_error(&port, CRANE_CAN_ERRCLASS_BUSOFF, d), CRANE_CAN_OK);
    assert_int_equal(state_of(), CRANE_CAN_STATE_BUS_OFF);
    d[1] = CRANE_CAN_ERRCRTL_ACTIVE; /* only a restart leaves bus-off */
    assert_int_equal(crane_can_port_mem_inject_error(&port, CRANE_CAN_ERRCLASS_CRTL, d), CRANE_CAN_OK);
    assert_int_equal(state_of(), CRANE_CAN_STATE_BUS_OFF);
    crane_can_frame_t f = frame(0x202U, 0U);
    assert_int_equal(crane_can_port_send(&port, &f), CRANE_CAN_ERR_BUS_OFF);
    crane_can_frame_t got;
    assert_int_equal(crane_can_port_mem_take_tx(&port, &got), CRANE_CAN_ERR_AGAIN); /* nothing went out */
    d[1] = 0U;
    assert_int_equal(crane_can_port_mem_inject_error(&port, CRANE_CAN_ERRCLASS_RESTARTED, d), CRANE_CAN_OK);
    assert_int_equal(state_of(), CRANE_CAN_STATE_ERROR_ACTIVE);
    assert_int_equal(crane_can_port_send(&port, &f), CRANE_CAN_OK);
    d[1] = CRANE_CAN_ERRCRTL_RX_OVERFLOW;
    assert_int_equal(crane_can_port_mem_inject_error(&port, CRANE_CAN_ERRCLASS_CRTL, d), CRANE_CAN_OK);
    assert_int_equal(state_of(), CRANE_CAN_STATE_ERROR_ACTIVE);
    crane_can_port_counters_t c;
    (void)crane_can_port_counters(&port, &c);
    assert_int_equal(c.error_frames, 8U);
    assert_int_equal(c.error_warning, 1U);
    assert_int_equal(c.error_passive, 1U);
    assert_int_equal(c.bus_off, 1U);
    assert_int_equal(c.restarts, 1U);
    assert_int_equal(c.controller_overflow, 1U);
    assert_int_equal(c.tx_dropped, 1U);
    assert_string_equal(crane_can_state_name(CRANE_CAN_STATE_BUS_OFF), "BUS_OFF");
    assert_string_equal(crane_can_state_name((crane_can_state_t)7), "INVALID");
}

/* A flood of error frames between data frames: every data frame still arrives,
 * none of the error frames does. */
static void test_error_flood(void **state)
{
    (void)state;
    assert_int_equal(crane_can_port_open_memory(&port, NULL, 0U), CRANE_CAN_OK);
    uint8_t d[8] = { 0 };
    d[1] = CRANE_CAN_ERRCRTL_TX_PASSIVE;
    uint32_t data_frames = 0U;
    for (uint32_t i = 0U; i < 5000U; i++) {
        (void)crane_can_port_mem_inject_error(&port, CRANE_CAN_ERRCLASS_CRTL | CRANE_CAN_ERRCLASS_PROT, d);
        if ((i % 100U) == 0U) {
            crane_can_frame_t f = frame(0x186U, (uint8_t)i);
            assert_int_equal(crane_can_port_mem_inject(&port, &f, i), CRANE_CAN_OK);
            crane_can_frame_t got;
            assert_int_equal(crane_can_port_receive(&port, &got, NULL), CRANE_CAN_OK);
            assert_int_equal(got.id, 0x186U);
            data_frames++;
        }
    }
    crane_can_port_counters_t c;
    (void)crane_can_port_counters(&port, &c);
    assert_int_equal(c.error_frames, 5000U);
    assert_int_equal(c.rx_frames, data_frames);
    assert_int_equal(c.error_passive, 1U); /* a transition, not a count of reports */
    assert_int_equal(state_of(), CRANE_CAN_STATE_ERROR_PASSIVE);
}

static void test_bad_args_and_closed(void **state)
{
    (void)state;
    crane_can_frame_t f = frame(0x100U, 0U);
    bool r = false;
    crane_can_state_t s;
    crane_can_port_counters_t c;
    uint8_t d[8] = { 0 };
    const crane_can_filter_t wide = { 0x800U, 0x7FFU };
    crane_can_filter_t many[CRANE_CAN_PORT_MAX_FILTERS + 1U];
    (void)memset(many, 0, sizeof(many));
    assert_int_equal(crane_can_port_open_memory(NULL, NULL, 0U), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_open_memory(&port, NULL, 1U), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_can_port_open_memory(&port, &wide, 1U), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_can_port_open_memory(&port, many, CRANE_CAN_PORT_MAX_FILTERS + 1U), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_can_port_open(NULL, "vcan0", NULL, 0U), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_open(&port, NULL, NULL, 0U), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_open(&port, "", NULL, 0U), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_can_port_open(&port, "a_name_that_is_too_long0", NULL, 0U), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_can_port_open(&port, "nosuchcan7", NULL, 0U), CRANE_CAN_ERR_IFNAME);
    assert_int_equal(crane_can_port_open(&port, "vcan0", &wide, 1U), CRANE_CAN_ERR_ARG);
    /* after a failed open the port is closed */
    assert_int_equal(crane_can_port_send(&port, &f), CRANE_CAN_ERR_CLOSED);
    assert_int_equal(crane_can_port_receive(&port, &f, NULL), CRANE_CAN_ERR_CLOSED);
    assert_int_equal(crane_can_port_poll(&port, 0, &r), CRANE_CAN_ERR_CLOSED);
    assert_int_equal(crane_can_port_state(&port, &s), CRANE_CAN_ERR_CLOSED);
    assert_int_equal(crane_can_port_close(&port), CRANE_CAN_OK);
    assert_int_equal(crane_can_port_close(NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_send(NULL, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_send(&port, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_receive(NULL, &f, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_poll(&port, 0, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_state(&port, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_counters(NULL, &c), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_apply_error_frame(NULL, 0U, d), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_apply_error_frame(&port, 0U, NULL), CRANE_CAN_ERR_NULL);
    /* test-double controls refuse a port that is not a memory port */
    assert_int_equal(crane_can_port_mem_inject(&port, &f, 0U), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_can_port_mem_inject_error(&port, 0U, d), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_can_port_mem_take_tx(&port, &f), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_can_port_mem_inject(NULL, &f, 0U), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_mem_take_tx(&port, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_open_memory(&port, NULL, 0U), CRANE_CAN_OK);
    f.dlc = 9U;
    assert_int_equal(crane_can_port_mem_inject(&port, &f, 0U), CRANE_CAN_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_filters_and_order),
        cmocka_unit_test(test_rx_queue_bounded),
        cmocka_unit_test(test_tx_queue_bounded),
        cmocka_unit_test(test_error_states),
        cmocka_unit_test(test_error_flood),
        cmocka_unit_test(test_bad_args_and_closed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
