/*
 * sd_notify client without libsystemd (see craneruntime/sd_notify.h).
 */
#define _GNU_SOURCE /* cppcheck-suppress misra-c2012-21.1 ; feature-test macro for SOCK_CLOEXEC, MSG_NOSIGNAL */
#include "craneruntime/sd_notify.h"

#include <errno.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

crane_sd_status_t crane_sd_open_address(crane_sd_notifier_t *n, const char *address)
{
    crane_sd_status_t st = CRANE_SD_OK;
    if (n == NULL) {
        return CRANE_SD_E_ARG;
    }
    (void)memset(n, 0, sizeof *n);
    n->fd = -1;
    if ((address == NULL) || (address[0] == '\0')) {
        return CRANE_SD_OK; /* not under systemd: disabled */
    }
    const size_t len = strlen(address);
    if (((address[0] != '/') && (address[0] != '@')) || (len < 2U) || (len >= CRANE_SD_PATH_MAX)) {
        return CRANE_SD_E_ADDRESS;
    }
    (void)memcpy(n->path, address, len);
    if (address[0] == '@') {
        n->path[0] = '\0'; /* abstract namespace: leading NUL, no terminator counted */
        n->addr_len = (uint32_t)(offsetof(struct sockaddr_un, sun_path) + len);
    } else {
        n->addr_len = (uint32_t)(offsetof(struct sockaddr_un, sun_path) + len + 1U);
    }
    n->fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (n->fd < 0) {
        st = CRANE_SD_E_SOCKET;
    } else {
        n->enabled = true;
    }
    return st;
}

crane_sd_status_t crane_sd_open(crane_sd_notifier_t *n, bool unset_environment)
{
    const char *addr = getenv("NOTIFY_SOCKET"); /* cppcheck-suppress misra-c2012-21.8 ; systemd passes the socket in the environment (sd_notify(3)), read once at start-up */
    const crane_sd_status_t st = crane_sd_open_address(n, addr);
    if (unset_environment) {
        (void)unsetenv("NOTIFY_SOCKET");
    }
    return st;
}

bool crane_sd_enabled(const crane_sd_notifier_t *n)
{
    return (n != NULL) && n->enabled;
}

crane_sd_status_t crane_sd_send(const crane_sd_notifier_t *n, const char *message)
{
    if ((n == NULL) || (message == NULL) || (strlen(message) > CRANE_SD_NOTIFY_MAX)) {
        return CRANE_SD_E_ARG;
    }
    if (!n->enabled) {
        return CRANE_SD_OK;
    }
    struct sockaddr_un sa;
    (void)memset(&sa, 0, sizeof sa);
    sa.sun_family = AF_UNIX;
    (void)memcpy(sa.sun_path, n->path, sizeof n->path < sizeof sa.sun_path ? sizeof n->path : sizeof sa.sun_path);
    const size_t len = strlen(message);
    ssize_t sent;
    do {
        sent = sendto(n->fd, message, len, MSG_NOSIGNAL, (const struct sockaddr *)&sa, (socklen_t)n->addr_len);
    } while ((sent < 0) && (errno == EINTR)); /* cppcheck-suppress misra-c2012-22.10 ; errno of the failed POSIX sendto() */
    return ((sent >= 0) && ((size_t)sent == len)) ? CRANE_SD_OK : CRANE_SD_E_SEND;
}

crane_sd_status_t crane_sd_ready(const crane_sd_notifier_t *n)
{
    return crane_sd_send(n, "READY=1");
}

crane_sd_status_t crane_sd_watchdog(const crane_sd_notifier_t *n)
{
    return crane_sd_send(n, "WATCHDOG=1");
}

crane_sd_status_t crane_sd_stopping(const crane_sd_notifier_t *n)
{
    return crane_sd_send(n, "STOPPING=1");
}

crane_sd_status_t crane_sd_status(const crane_sd_notifier_t *n, const char *text)
{
    if (text == NULL) {
        return CRANE_SD_E_ARG;
    }
    char msg[CRANE_SD_NOTIFY_MAX + 1U];
    const size_t prefix = sizeof "STATUS=" - 1U;
    (void)memcpy(msg, "STATUS=", prefix);
    size_t i = 0U;
    while ((text[i] != '\0') && (text[i] != '\n') && ((prefix + i) < CRANE_SD_NOTIFY_MAX)) {
        msg[prefix + i] = text[i];
        i++;
    }
    msg[prefix + i] = '\0';
    return crane_sd_send(n, msg);
}

uint64_t crane_sd_watchdog_usec(void)
{
    /* WATCHDOG_USEC applies only when WATCHDOG_PID is absent or names this process (sd_watchdog_enabled(3)). */
    uint64_t usec = 0U;
    unsigned long long v = 0ULL;
    bool valid = false;
    const char *u = getenv("WATCHDOG_USEC"); /* cppcheck-suppress misra-c2012-21.8 ; systemd's watchdog protocol, read at start-up */
    if (u != NULL) {
        char *end = NULL;
        errno = 0;
        v = strtoull(u, &end, 10);
        valid = (errno == 0) && (end != u) && (*end == '\0'); /* cppcheck-suppress misra-c2012-22.10 ; strtoull sets errno (C11 7.22.1.4) */
    }
    if (valid) {
        const char *p = getenv("WATCHDOG_PID"); /* cppcheck-suppress misra-c2012-21.8 ; systemd names the watchdog process in the environment, read at start-up */
        if (p != NULL) {
            char *pend = NULL;
            errno = 0;
            const long pid = strtol(p, &pend, 10);
            valid = (errno == 0) && (pend != p) && (*pend == '\0') && (pid == (long)getpid()); /* cppcheck-suppress misra-c2012-22.10 ; strtol sets errno */
        }
    }
    if (valid) {
        usec = (uint64_t)v;
    }
    return usec;
}

void crane_sd_close(crane_sd_notifier_t *n)
{
    if ((n != NULL) && (n->fd >= 0)) {
        (void)close(n->fd);
        n->fd = -1;
        n->enabled = false;
    }
}
