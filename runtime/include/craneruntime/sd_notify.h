/*
 * craneruntime/sd_notify.h - a dependency-free client of systemd's notification protocol
 * (sd_notify(3)): one AF_UNIX datagram per message to the socket named by $NOTIFY_SOCKET, which
 * is a filesystem path ("/run/systemd/notify") or, with a leading '@', an abstract-namespace name.
 *
 * No libsystemd, no heap, no threads; every call is one non-blocking sendto() on a socket opened
 * once. Without $NOTIFY_SOCKET (not started by systemd, or NotifyAccess=none) every call is a
 * successful no-op, so the runtime behaves the same on a bench.
 *
 * Watchdog contract (docs/DEPLOYMENT.md): the runtime sends WATCHDOG=1 only from a scan cycle that
 * met its deadline with healthy inputs; when the cycle stalls or the program is faulted it stops
 * notifying, systemd kills and restarts it after WatchdogSec, and meanwhile the drive-side watchdog
 * (CAN heartbeat timeout) has braked the drives.
 */
#ifndef CRANERUNTIME_SD_NOTIFY_H
#define CRANERUNTIME_SD_NOTIFY_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define CRANE_SD_NOTIFY_MAX 256U   /**< longest message sent, including "STATUS=" */
#define CRANE_SD_PATH_MAX 108U     /**< sizeof(sun_path) on Linux */

typedef enum {
    CRANE_SD_OK = 0,          /**< sent, or disabled (no $NOTIFY_SOCKET) */
    CRANE_SD_E_ADDRESS = -1,  /**< $NOTIFY_SOCKET is neither an absolute path nor '@name', or too long */
    CRANE_SD_E_SOCKET = -2,   /**< socket() failed */
    CRANE_SD_E_SEND = -3,     /**< sendto() failed (errno kept); the message is lost, not queued */
    CRANE_SD_E_ARG = -4       /**< NULL or over-long message */
} crane_sd_status_t;

typedef struct {
    int fd;                           /**< datagram socket, -1 when disabled */
    uint32_t addr_len;                /**< socklen of the address */
    char path[CRANE_SD_PATH_MAX];     /**< sun_path as sent: abstract names start with NUL */
    bool enabled;
} crane_sd_notifier_t;

/**
 * Reads $NOTIFY_SOCKET (when unset: disabled, CRANE_SD_OK) and opens the socket. With
 * unset_environment, removes NOTIFY_SOCKET from the environment so child processes do not inherit it.
 */
crane_sd_status_t crane_sd_open(crane_sd_notifier_t *n, bool unset_environment);

/** Same, with the socket address given explicitly (NULL or "" = disabled); for tests and tools. */
crane_sd_status_t crane_sd_open_address(crane_sd_notifier_t *n, const char *address);

/** Sends one raw message, e.g. "READY=1\nSTATUS=running". */
crane_sd_status_t crane_sd_send(const crane_sd_notifier_t *n, const char *message);

crane_sd_status_t crane_sd_ready(const crane_sd_notifier_t *n);     /**< "READY=1" */
crane_sd_status_t crane_sd_watchdog(const crane_sd_notifier_t *n);  /**< "WATCHDOG=1" */
crane_sd_status_t crane_sd_stopping(const crane_sd_notifier_t *n);  /**< "STOPPING=1" */
/** "STATUS=<text>"; text is cut at the first newline and at CRANE_SD_NOTIFY_MAX. */
crane_sd_status_t crane_sd_status(const crane_sd_notifier_t *n, const char *text);

/**
 * The watchdog period systemd asks for: $WATCHDOG_USEC when set and $WATCHDOG_PID is unset or this
 * process; 0 when the watchdog is off. Notify at least twice per period (sd_watchdog_enabled(3)).
 */
uint64_t crane_sd_watchdog_usec(void);

bool crane_sd_enabled(const crane_sd_notifier_t *n);
void crane_sd_close(crane_sd_notifier_t *n);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_SD_NOTIFY_H */
