/* SocketCAN port (can/src/can_port.c) on a real vcan0, and its argument checks anywhere.
 *
 * The peers are other real sockets on the same interface: a second crane port, and a plain
 * CAN_RAW socket for what the port's API never sends (error frames). The vcan cases count frames
 * exactly, so they need a bus nobody else uses: the throw-away VM's vcan0 (VCAN_VM=1, set by
 * tools/vcan-vm/run-in-vm.sh; tools/coverage.sh runs this binary there), or an interface named by
 * CRANE_TEST_VCAN. Elsewhere they are skipped (this host's kernel has no CAN at all). The last test
 * takes the interface down and up again, so it runs only inside the VM. */
#include <errno.h>
#include <net/if.h>
#include <poll.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cmocka.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include "cranecan/can_port.h"
#include "cranecan/can_port_mem.h"

static const char *IFACE = "vcan0";

static crane_can_port_t a;
static crane_can_port_t b;

static crane_can_frame_t data_frame(uint32_t id, uint8_t dlc, uint8_t fill)
{
    crane_can_frame_t f;
    (void)memset(&f, 0, sizeof(f));
    f.id = id;
    f.dlc = dlc;
    for (uint8_t i = 0U; i < dlc; i++) {
        f.data[i] = (uint8_t)(fill + i);
    }
    return f;
}

/* Opens `port` on the private test bus, or skips the test where there is none. */
static void open_or_skip(crane_can_port_t *port, const crane_can_filter_t *filters, uint32_t n)
{
    if ((getenv("CRANE_TEST_VCAN") == NULL) && (getenv("VCAN_VM") == NULL)) {
        skip();
    }
    /* a bus that was asked for must be there */
    assert_int_equal(crane_can_port_open(port, IFACE, filters, n), CRANE_CAN_OK);
}

/* Receives one data frame, waiting up to 2 s (the VM is slow, never a timing verdict). */
static int32_t receive_wait(crane_can_port_t *port, crane_can_frame_t *f, uint64_t *t_ns)
{
    int32_t rc = crane_can_port_receive(port, f, t_ns);
    for (int k = 0; (k < 20) && (rc == CRANE_CAN_ERR_AGAIN); k++) {
        bool readable = false;
        assert_int_equal(crane_can_port_poll(port, 100, &readable), CRANE_CAN_OK);
        rc = crane_can_port_receive(port, f, t_ns);
    }
    return rc;
}

/* Nothing more arrives within 200 ms. */
static void assert_quiet(crane_can_port_t *port)
{
    crane_can_frame_t f;
    bool readable = true;
    assert_int_equal(crane_can_port_poll(port, 200, &readable), CRANE_CAN_OK);
    assert_false(readable);
    assert_int_equal(crane_can_port_receive(port, &f, NULL), CRANE_CAN_ERR_AGAIN);
}

static uint64_t realtime_ns(void)
{
    struct timespec ts;
    assert_int_equal(clock_gettime(CLOCK_REALTIME, &ts), 0);
    return ((uint64_t)ts.tv_sec * 1000000000ULL) + (uint64_t)ts.tv_nsec;
}

static int close_ports(void **state)
{
    (void)state;
    (void)crane_can_port_close(&a);
    (void)crane_can_port_close(&b);
    return 0;
}

/* ---- anywhere: the checks before any socket call --------------------------------------- */

static void test_open_arguments(void **state)
{
    (void)state;
    const crane_can_filter_t ok = { 0x182U, 0x7FFU };
    const crane_can_filter_t wide = { 0x800U, 0x7FFU };
    assert_int_equal(crane_can_port_open(NULL, IFACE, NULL, 0U), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_open(&a, NULL, NULL, 0U), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_open(&a, "", NULL, 0U), CRANE_CAN_ERR_ARG);
    /* IFNAMSIZ is 16 with the NUL: 15 characters are a valid length, 16 are not */
    assert_int_equal(crane_can_port_open(&a, "abcdefghijklmnop", &ok, 1U), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_can_port_open(&a, "abcdefghijklmno", &ok, 1U), CRANE_CAN_ERR_IFNAME);
    assert_int_equal(a.last_errno, ENODEV);
    assert_int_equal(crane_can_port_open(&a, IFACE, &wide, 1U), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_can_port_open(&a, IFACE, &ok, CRANE_CAN_PORT_MAX_FILTERS + 1U), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_can_port_open(&a, IFACE, NULL, 1U), CRANE_CAN_ERR_ARG);
    /* an interface that exists but is not CAN: without AF_CAN the socket fails, with it the
     * bind does; either way a system error with errno, and no descriptor left open */
    assert_int_equal(crane_can_port_open(&a, "lo", &ok, 1U), CRANE_CAN_ERR_SYS);
    assert_int_not_equal(a.last_errno, 0);
    assert_int_equal(a.fd, -1);
    crane_can_state_t st;
    assert_int_equal(crane_can_port_state(&a, &st), CRANE_CAN_ERR_CLOSED);
}

static void test_closed_and_null(void **state)
{
    (void)state;
    crane_can_frame_t f = data_frame(0x182U, 8U, 0U);
    crane_can_port_counters_t c;
    crane_can_state_t st;
    bool readable = true;
    (void)memset(&a, 0, sizeof(a));
    assert_int_equal(crane_can_port_close(&a), CRANE_CAN_OK); /* closing a closed port is OK */
    assert_int_equal(crane_can_port_close(NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_send(&a, &f), CRANE_CAN_ERR_CLOSED);
    assert_int_equal(crane_can_port_send(NULL, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_send(&a, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_receive(&a, &f, NULL), CRANE_CAN_ERR_CLOSED);
    assert_int_equal(crane_can_port_receive(NULL, &f, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_receive(&a, NULL, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_poll(&a, 0, &readable), CRANE_CAN_ERR_CLOSED);
    assert_false(readable);
    assert_int_equal(crane_can_port_poll(NULL, 0, &readable), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_poll(&a, 0, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_state(NULL, &st), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_state(&a, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_counters(NULL, &c), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_counters(&a, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_apply_error_frame(&a, 0U, NULL), CRANE_CAN_ERR_NULL);
    /* the test-double controls refuse a port that is not a memory port */
    const uint8_t data[8] = { 0U };
    assert_int_equal(crane_can_port_mem_inject_error(&a, CRANE_CAN_ERRCLASS_BUSOFF, data), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_can_port_mem_set_tx_capacity(&a, 1U), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_can_port_mem_inject_error(NULL, 0U, data), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_mem_inject_error(&a, 0U, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_can_port_mem_set_tx_capacity(NULL, 1U), CRANE_CAN_ERR_NULL);
    assert_int_equal(a.state, CRANE_CAN_STATE_ERROR_ACTIVE);
}

static void test_state_names(void **state)
{
    (void)state;
    assert_string_equal(crane_can_state_name(CRANE_CAN_STATE_ERROR_ACTIVE), "ERROR_ACTIVE");
    assert_string_equal(crane_can_state_name(CRANE_CAN_STATE_ERROR_WARNING), "ERROR_WARNING");
    assert_string_equal(crane_can_state_name(CRANE_CAN_STATE_ERROR_PASSIVE), "ERROR_PASSIVE");
    assert_string_equal(crane_can_state_name(CRANE_CAN_STATE_BUS_OFF), "BUS_OFF");
    assert_string_equal(crane_can_state_name((crane_can_state_t)4), "INVALID");
    assert_string_equal(crane_can_state_name((crane_can_state_t)-1), "INVALID");
}

/* ---- on vcan0 ------------------------------------------------------------------------------ */

/* Kernel filters admit exactly the configured standard data frames; an unfiltered port sees
 * standard, extended and remote frames as such; data and kernel timestamps arrive intact. */
static void test_vcan_filters_and_formats(void **state)
{
    (void)state;
    const crane_can_filter_t only = { 0x182U, 0x7FFU };
    open_or_skip(&a, &only, 1U);
    assert_int_equal(crane_can_port_open(&b, IFACE, NULL, 0U), CRANE_CAN_OK);
    crane_can_port_t c;
    assert_int_equal(crane_can_port_open(&c, IFACE, NULL, 0U), CRANE_CAN_OK);

    crane_can_frame_t other = data_frame(0x183U, 8U, 0x10U);
    crane_can_frame_t ext = data_frame(0x182U, 4U, 0x20U);
    ext.extended = true;
    crane_can_frame_t ext_big = data_frame(0x1ABCDEF0U, 2U, 0x30U);
    ext_big.extended = true;
    crane_can_frame_t rtr = data_frame(0x182U, 0U, 0U);
    rtr.remote = true;
    crane_can_frame_t want = data_frame(0x182U, 8U, 0x40U);
    crane_can_frame_t bad = data_frame(0x800U, 8U, 0U); /* 12 bits in a standard identifier */
    assert_int_equal(crane_can_port_send(&b, &bad), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_can_port_send(&b, &other), CRANE_CAN_OK);
    assert_int_equal(crane_can_port_send(&b, &ext), CRANE_CAN_OK);
    assert_int_equal(crane_can_port_send(&b, &ext_big), CRANE_CAN_OK);
    assert_int_equal(crane_can_port_send(&b, &rtr), CRANE_CAN_OK);
    const uint64_t t_before = realtime_ns();
    assert_int_equal(crane_can_port_send(&b, &want), CRANE_CAN_OK);

    crane_can_frame_t got;
    uint64_t t_ns = 0U;
    assert_int_equal(receive_wait(&a, &got, &t_ns), CRANE_CAN_OK);
    assert_memory_equal(&got, &want, sizeof(got));
    /* the kernel's CLOCK_REALTIME receive stamp: between the send and now */
    assert_true(t_ns >= t_before);
    assert_true(t_ns <= realtime_ns());
    assert_quiet(&a);

    const crane_can_frame_t seq[] = { other, ext, ext_big, rtr, want };
    for (size_t k = 0U; k < (sizeof(seq) / sizeof(seq[0])); k++) {
        assert_int_equal(receive_wait(&c, &got, NULL), CRANE_CAN_OK);
        assert_int_equal(got.id, seq[k].id);
        assert_int_equal(got.extended, seq[k].extended);
        assert_int_equal(got.remote, seq[k].remote);
        assert_int_equal(got.dlc, seq[k].dlc);
        if (!seq[k].remote) {
            assert_memory_equal(got.data, seq[k].data, seq[k].dlc);
        }
    }
    assert_quiet(&c);

    crane_can_port_counters_t n;
    assert_int_equal(crane_can_port_counters(&b, &n), CRANE_CAN_OK);
    assert_int_equal(n.tx_frames, 5U);
    assert_int_equal(n.tx_dropped, 0U);
    assert_int_equal(crane_can_port_counters(&a, &n), CRANE_CAN_OK);
    assert_int_equal(n.rx_frames, 1U);
    assert_int_equal(crane_can_port_counters(&c, &n), CRANE_CAN_OK);
    assert_int_equal(n.rx_frames, 5U);
    assert_int_equal(crane_can_port_close(&c), CRANE_CAN_OK);
    assert_int_equal(c.fd, -1);
    assert_int_equal(crane_can_port_send(&c, &want), CRANE_CAN_ERR_CLOSED);
}

/* poll: 0 ms just looks, a timeout waits for the frame; readable only when there is one. */
static void test_vcan_poll(void **state)
{
    (void)state;
    open_or_skip(&a, NULL, 0U);
    assert_int_equal(crane_can_port_open(&b, IFACE, NULL, 0U), CRANE_CAN_OK);
    bool readable = true;
    assert_int_equal(crane_can_port_poll(&a, 0, &readable), CRANE_CAN_OK);
    assert_false(readable);
    const crane_can_frame_t f = data_frame(0x205U, 8U, 1U);
    assert_int_equal(crane_can_port_send(&b, &f), CRANE_CAN_OK);
    assert_int_equal(crane_can_port_poll(&a, 2000, &readable), CRANE_CAN_OK);
    assert_true(readable);
    crane_can_frame_t got;
    assert_int_equal(crane_can_port_receive(&a, &got, NULL), CRANE_CAN_OK);
    assert_int_equal(got.id, 0x205U);
    assert_int_equal(crane_can_port_poll(&a, 0, &readable), CRANE_CAN_OK);
    assert_false(readable);
}

/* A raw CAN socket on vcan0, for frames the port API never produces. */
static int raw_peer(void)
{
    const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    assert_true(fd >= 0);
    struct sockaddr_can addr;
    (void)memset(&addr, 0, sizeof(addr));
    addr.can_family = AF_CAN;
    addr.can_ifindex = (int)if_nametoindex(IFACE);
    assert_int_equal(bind(fd, (const struct sockaddr *)&addr, sizeof(addr)), 0);
    return fd;
}

static void raw_error_frame(int fd, uint32_t err_class, uint8_t d1)
{
    struct can_frame kf;
    (void)memset(&kf, 0, sizeof(kf));
    kf.can_id = CAN_ERR_FLAG | err_class;
    kf.len = 8U;
    kf.data[1] = d1;
    assert_int_equal(write(fd, &kf, sizeof(kf)), (ssize_t)sizeof(kf));
}

/* Error frames from the kernel path: consumed (never returned), the bus state follows them, a
 * bus-off port refuses to send, and a flood costs one receive call at most the budget. Error
 * frames pass whatever data filters the port has. */
static void test_vcan_error_frames(void **state)
{
    (void)state;
    const crane_can_filter_t only = { 0x182U, 0x7FFU };
    open_or_skip(&a, &only, 1U);
    const int peer = raw_peer();
    crane_can_state_t st;
    crane_can_frame_t got;

    raw_error_frame(peer, CAN_ERR_CRTL, CRANE_CAN_ERRCRTL_RX_PASSIVE);
    raw_error_frame(peer, CAN_ERR_BUSOFF, 0U);
    const crane_can_frame_t f = data_frame(0x182U, 8U, 9U);
    struct can_frame kf;
    (void)memset(&kf, 0, sizeof(kf));
    kf.can_id = f.id;
    kf.len = f.dlc;
    (void)memcpy(kf.data, f.data, f.dlc);
    assert_int_equal(write(peer, &kf, sizeof(kf)), (ssize_t)sizeof(kf));
    assert_int_equal(receive_wait(&a, &got, NULL), CRANE_CAN_OK);
    assert_memory_equal(&got, &f, sizeof(got)); /* the data frame behind two error frames */
    assert_int_equal(crane_can_port_state(&a, &st), CRANE_CAN_OK);
    assert_int_equal(st, CRANE_CAN_STATE_BUS_OFF);
    crane_can_port_counters_t n;
    assert_int_equal(crane_can_port_counters(&a, &n), CRANE_CAN_OK);
    assert_int_equal(n.error_frames, 2U);
    assert_int_equal(n.error_passive, 1U);
    assert_int_equal(n.bus_off, 1U);
    assert_int_equal(crane_can_port_send(&a, &f), CRANE_CAN_ERR_BUS_OFF);
    assert_int_equal(crane_can_port_counters(&a, &n), CRANE_CAN_OK);
    assert_int_equal(n.tx_dropped, 1U);
    assert_int_equal(n.tx_frames, 0U);

    raw_error_frame(peer, CAN_ERR_RESTARTED, 0U);
    assert_int_equal(receive_wait(&a, &got, NULL), CRANE_CAN_ERR_AGAIN);
    assert_int_equal(crane_can_port_state(&a, &st), CRANE_CAN_OK);
    assert_int_equal(st, CRANE_CAN_STATE_ERROR_ACTIVE);
    assert_int_equal(crane_can_port_send(&a, &f), CRANE_CAN_OK);

    /* a flood: the socket buffer is raised so that none of it is dropped, then one receive
     * call consumes exactly the budget and reports nothing, the next one the rest */
    const int big = 1 << 20;
    assert_int_equal(setsockopt(a.fd, SOL_SOCKET, SO_RCVBUFFORCE, &big, sizeof(big)), 0);
    const uint32_t flood = CRANE_CAN_PORT_RX_BUDGET + 10U;
    for (uint32_t k = 0U; k < flood; k++) {
        raw_error_frame(peer, CAN_ERR_PROT, 0U);
    }
    assert_int_equal(crane_can_port_counters(&a, &n), CRANE_CAN_OK);
    const uint64_t before = n.error_frames;
    bool readable = false;
    assert_int_equal(crane_can_port_poll(&a, 2000, &readable), CRANE_CAN_OK);
    assert_true(readable);
    (void)usleep(200000); /* let the loopback deliver the whole flood */
    assert_int_equal(crane_can_port_receive(&a, &got, NULL), CRANE_CAN_ERR_AGAIN);
    assert_int_equal(crane_can_port_counters(&a, &n), CRANE_CAN_OK);
    assert_int_equal(n.error_frames - before, CRANE_CAN_PORT_RX_BUDGET);
    assert_int_equal(crane_can_port_receive(&a, &got, NULL), CRANE_CAN_ERR_AGAIN);
    assert_int_equal(crane_can_port_counters(&a, &n), CRANE_CAN_OK);
    assert_int_equal(n.error_frames - before, flood);
    (void)close(peer);
}

/* The kernel's receive queue is bounded: a reader that falls behind loses frames, and every lost
 * frame is counted (SO_RXQ_OVFL), so received + dropped = sent once a frame after the loss came. */
static void test_vcan_rx_overflow_counted(void **state)
{
    (void)state;
    open_or_skip(&a, NULL, 0U);
    assert_int_equal(crane_can_port_open(&b, IFACE, NULL, 0U), CRANE_CAN_OK);
    const uint32_t sent = 400U;
    crane_can_port_counters_t n;
    for (uint32_t k = 0U; k < sent; k++) {
        const crane_can_frame_t f = data_frame(0x182U, 8U, (uint8_t)k);
        int32_t rc = crane_can_port_send(&b, &f);
        /* should the kernel push back, the port's backlog takes it; let poll flush it */
        for (int t = 0; (t < 50) && (rc == CRANE_CAN_ERR_TX_FULL); t++) {
            bool readable = false;
            assert_int_equal(crane_can_port_poll(&b, 10, &readable), CRANE_CAN_OK);
            rc = crane_can_port_send(&b, &f);
        }
        assert_int_equal(rc, CRANE_CAN_OK);
    }
    assert_int_equal(crane_can_port_counters(&b, &n), CRANE_CAN_OK);
    for (int t = 0; (t < 50) && (n.tx_frames < sent); t++) {
        bool readable = false;
        assert_int_equal(crane_can_port_poll(&b, 10, &readable), CRANE_CAN_OK);
        assert_int_equal(crane_can_port_counters(&b, &n), CRANE_CAN_OK);
    }
    assert_int_equal(n.tx_frames, sent);
    (void)usleep(200000);
    crane_can_frame_t got;
    while (crane_can_port_receive(&a, &got, NULL) == CRANE_CAN_OK) {
    }
    /* the kernel reports its drop count with the next frame it queues after the drops */
    const crane_can_frame_t last = data_frame(0x183U, 8U, 0U);
    assert_int_equal(crane_can_port_send(&b, &last), CRANE_CAN_OK);
    assert_int_equal(receive_wait(&a, &got, NULL), CRANE_CAN_OK);
    assert_int_equal(got.id, 0x183U);
    assert_int_equal(crane_can_port_counters(&a, &n), CRANE_CAN_OK);
    print_message("overflow: %llu of %u frames received, %llu dropped\n", (unsigned long long)n.rx_frames,
                  (unsigned)(sent + 1U), (unsigned long long)n.rx_dropped);
    assert_true(n.rx_dropped > 0U);
    assert_true(n.rx_frames > 1U);
    assert_int_equal(n.rx_frames + n.rx_dropped, sent + 1U);
}

static void set_link(const char *ifname, bool up)
{
    struct ifreq ifr;
    const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    assert_true(fd >= 0);
    (void)memset(&ifr, 0, sizeof(ifr));
    (void)strncpy(ifr.ifr_name, ifname, IFNAMSIZ - 1);
    assert_int_equal(ioctl(fd, SIOCGIFFLAGS, &ifr), 0);
    if (up) {
        ifr.ifr_flags = (short)(ifr.ifr_flags | IFF_UP);
    } else {
        ifr.ifr_flags = (short)(ifr.ifr_flags & ~IFF_UP);
    }
    assert_int_equal(ioctl(fd, SIOCSIFFLAGS, &ifr), 0);
    (void)close(fd);
}

/* The interface goes down under an open port: poll, receive and send each report a system
 * error with the kernel's errno instead of "nothing to do"; after it comes back the same port
 * works again. Only in the throw-away VM: it takes vcan0 down. */
static void test_vcan_link_down(void **state)
{
    (void)state;
    if (getenv("VCAN_VM") == NULL) {
        skip();
    }
    open_or_skip(&a, NULL, 0U);
    assert_int_equal(crane_can_port_open(&b, IFACE, NULL, 0U), CRANE_CAN_OK);
    set_link(IFACE, false);
    bool readable = true;
    assert_int_equal(crane_can_port_poll(&a, 1000, &readable), CRANE_CAN_ERR_SYS);
    assert_int_equal(a.last_errno, EIO);
    crane_can_frame_t got;
    assert_int_equal(crane_can_port_receive(&a, &got, NULL), CRANE_CAN_ERR_SYS);
    assert_int_equal(a.last_errno, ENETDOWN);
    const crane_can_frame_t f = data_frame(0x182U, 8U, 3U);
    assert_int_equal(crane_can_port_receive(&b, &got, NULL), CRANE_CAN_ERR_SYS); /* b's pending error */
    assert_int_equal(crane_can_port_send(&b, &f), CRANE_CAN_ERR_SYS);
    assert_int_equal(b.last_errno, ENETDOWN);
    set_link(IFACE, true);
    assert_int_equal(crane_can_port_send(&b, &f), CRANE_CAN_OK);
    assert_int_equal(receive_wait(&a, &got, NULL), CRANE_CAN_OK);
    assert_memory_equal(&got, &f, sizeof(got));
}

int main(void)
{
    if (getenv("CRANE_TEST_VCAN") != NULL) {
        IFACE = getenv("CRANE_TEST_VCAN");
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_teardown(test_open_arguments, close_ports),
        cmocka_unit_test_teardown(test_closed_and_null, close_ports),
        cmocka_unit_test(test_state_names),
        cmocka_unit_test_teardown(test_vcan_filters_and_formats, close_ports),
        cmocka_unit_test_teardown(test_vcan_poll, close_ports),
        cmocka_unit_test_teardown(test_vcan_error_frames, close_ports),
        cmocka_unit_test_teardown(test_vcan_rx_overflow_counted, close_ports),
        cmocka_unit_test_teardown(test_vcan_link_down, close_ports),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
