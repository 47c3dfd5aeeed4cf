/*
 * cmocka tests of the sd_notify client against real AF_UNIX datagram sockets: a filesystem socket
 * in a fresh temporary directory and an abstract-namespace one, as systemd creates them.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cmocka.h>

#include "craneruntime/sd_notify.h"

typedef struct {
    int fd;
    char dir[64];
    char address[CRANE_SD_PATH_MAX]; /* as in $NOTIFY_SOCKET */
} server_t;

static void server_bind(server_t *s, int abstract_ns)
{
    struct sockaddr_un sa;
    socklen_t len;
    (void)memset(s, 0, sizeof *s);
    (void)memset(&sa, 0, sizeof sa);
    sa.sun_family = AF_UNIX;
    s->fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    assert_true(s->fd >= 0);
    if (abstract_ns) {
        (void)snprintf(s->address, sizeof s->address, "@crane-sd-test-%ld", (long)getpid());
        (void)memcpy(sa.sun_path + 1, s->address + 1, strlen(s->address) - 1U);
        len = (socklen_t)(offsetof(struct sockaddr_un, sun_path) + strlen(s->address));
    } else {
        (void)snprintf(s->dir, sizeof s->dir, "/tmp/crane-sd-XXXXXX");
        assert_non_null(mkdtemp(s->dir));
        (void)snprintf(s->address, sizeof s->address, "%s/notify", s->dir);
        (void)snprintf(sa.sun_path, sizeof sa.sun_path, "%s", s->address);
        len = (socklen_t)sizeof sa;
    }
    assert_int_equal(bind(s->fd, (struct sockaddr *)&sa, len), 0);
    struct timeval tv = {1, 0}; /* a lost message fails the test instead of hanging it */
    assert_int_equal(setsockopt(s->fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv), 0);
}

static void server_close(server_t *s)
{
    (void)close(s->fd);
    if (s->dir[0] != '\0') {
        (void)unlink(s->address);
        (void)rmdir(s->dir);
    }
}

static void expect_msg(const server_t *s, const char *want)
{
    char buf[512];
    const ssize_t n = recv(s->fd, buf, sizeof buf - 1U, 0);
    assert_true(n >= 0);
    buf[n] = '\0';
    assert_string_equal(buf, want);
}

static void messages(int abstract_ns)
{
    server_t s;
    crane_sd_notifier_t n;
    server_bind(&s, abstract_ns);
    assert_int_equal(crane_sd_open_address(&n, s.address), CRANE_SD_OK);
    assert_true(crane_sd_enabled(&n));
    assert_int_equal(crane_sd_ready(&n), CRANE_SD_OK);
    expect_msg(&s, "READY=1");
    assert_int_equal(crane_sd_watchdog(&n), CRANE_SD_OK);
    expect_msg(&s, "WATCHDOG=1");
    assert_int_equal(crane_sd_status(&n, "RUN cycle 10 ms, 0 overruns"), CRANE_SD_OK);
    expect_msg(&s, "STATUS=RUN cycle 10 ms, 0 overruns");
    assert_int_equal(crane_sd_status(&n, "first line\nREADY=1"), CRANE_SD_OK); /* no injection */
    expect_msg(&s, "STATUS=first line");
    assert_int_equal(crane_sd_send(&n, "READY=1\nSTATUS=multi"), CRANE_SD_OK);
    expect_msg(&s, "READY=1\nSTATUS=multi");
    assert_int_equal(crane_sd_stopping(&n), CRANE_SD_OK);
    expect_msg(&s, "STOPPING=1");
    crane_sd_close(&n);
    assert_false(crane_sd_enabled(&n));
    server_close(&s);
}

static void test_filesystem_socket(void **state)
{
    (void)state;
    messages(0);
}

static void test_abstract_socket(void **state)
{
    (void)state;
    messages(1);
}

static void test_status_truncated(void **state)
{
    (void)state;
    server_t s;
    crane_sd_notifier_t n;
    char long_text[600];
    char want[CRANE_SD_NOTIFY_MAX + 1U];
    (void)memset(long_text, 'a', sizeof long_text - 1U);
    long_text[sizeof long_text - 1U] = '\0';
    (void)snprintf(want, sizeof want, "STATUS=%.*s", (int)(CRANE_SD_NOTIFY_MAX - 7U), long_text);
    server_bind(&s, 0);
    assert_int_equal(crane_sd_open_address(&n, s.address), CRANE_SD_OK);
    assert_int_equal(crane_sd_status(&n, long_text), CRANE_SD_OK);
    expect_msg(&s, want);
    assert_int_equal(crane_sd_send(&n, long_text), CRANE_SD_E_ARG);
    crane_sd_close(&n);
    server_close(&s);
}

static void test_from_environment(void **state)
{
    (void)state;
    server_t s;
    crane_sd_notifier_t n;
    server_bind(&s, 1);
    assert_int_equal(setenv("NOTIFY_SOCKET", s.address, 1), 0);
    assert_int_equal(crane_sd_open(&n, true), CRANE_SD_OK);
    assert_null(getenv("NOTIFY_SOCKET")); /* children do not inherit it */
    assert_int_equal(crane_sd_watchdog(&n), CRANE_SD_OK);
    expect_msg(&s, "WATCHDOG=1");
    crane_sd_close(&n);
    server_close(&s);
}

static void test_disabled_without_socket(void **state)
{
    (void)state;
    crane_sd_notifier_t n;
    assert_int_equal(unsetenv("NOTIFY_SOCKET"), 0);
    assert_int_equal(crane_sd_open(&n, false), CRANE_SD_OK);
    assert_false(crane_sd_enabled(&n));
    assert_int_equal(crane_sd_ready(&n), CRANE_SD_OK);
    assert_int_equal(crane_sd_watchdog(&n), CRANE_SD_OK);
    assert_int_equal(crane_sd_open_address(&n, ""), CRANE_SD_OK);
    assert_false(crane_sd_enabled(&n));
}

static void test_bad_addresses(void **state)
{
    (void)state;
    crane_sd_notifier_t n;
    char too_long[200];
    (void)memset(too_long, 'x', sizeof too_long - 1U);
    too_long[0] = '/';
    too_long[sizeof too_long - 1U] = '\0';
    assert_int_equal(crane_sd_open_address(&n, "relative/path"), CRANE_SD_E_ADDRESS);
    assert_int_equal(crane_sd_open_address(&n, "@"), CRANE_SD_E_ADDRESS);
    assert_int_equal(crane_sd_open_address(&n, too_long), CRANE_SD_E_ADDRESS);
    assert_int_equal(crane_sd_open_address(NULL, "/run/x"), CRANE_SD_E_ARG);
    assert_int_equal(crane_sd_send(NULL, "READY=1"), CRANE_SD_E_ARG);
}

static void test_send_to_missing_socket_fails(void **state)
{
    (void)state;
    crane_sd_notifier_t n;
    assert_int_equal(crane_sd_open_address(&n, "/nonexistent-crane-dir/notify"), CRANE_SD_OK);
    assert_int_equal(crane_sd_watchdog(&n), CRANE_SD_E_SEND); /* reported, never blocks */
    crane_sd_close(&n);
}

static void test_watchdog_usec(void **state)
{
    (void)state;
    char pid[32];
    (void)unsetenv("WATCHDOG_PID");
    (void)unsetenv("WATCHDOG_USEC");
    assert_int_equal(crane_sd_watchdog_usec(), 0);
    assert_int_equal(setenv("WATCHDOG_USEC", "500000", 1), 0);
    assert_int_equal(crane_sd_watchdog_usec(), 500000);
    (void)snprintf(pid, sizeof pid, "%ld", (long)getpid());
    assert_int_equal(setenv("WATCHDOG_PID", pid, 1), 0);
    assert_int_equal(crane_sd_watchdog_usec(), 500000);
    assert_int_equal(setenv("WATCHDOG_PID", "1", 1), 0); /* meant for another process */
    assert_int_equal(crane_sd_watchdog_usec(), 0);
    (void)unsetenv("WATCHDOG_PID");
    assert_int_equal(setenv("WATCHDOG_USEC", "12x", 1), 0);
    assert_int_equal(crane_sd_watchdog_usec(), 0);
    (void)unsetenv("WATCHDOG_USEC");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_filesystem_socket),
        cmocka_unit_test(test_abstract_socket),
        cmocka_unit_test(test_status_truncated),
        cmocka_unit_test(test_from_environment),
        cmocka_unit_test(test_disabled_without_socket),
        cmocka_unit_test(test_bad_addresses),
        cmocka_unit_test(test_send_to_missing_socket_fails),
        cmocka_unit_test(test_watchdog_usec),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
