/* CAN port: dispatch to the backend, and the SocketCAN backend (Linux).
 * See cranecan/can_port.h for the contract and /docs/CAN.md for deployment. */
#include <errno.h>
#include <fcntl.h>
#include <net/if.h>
#include <poll.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/uio.h>
/* cppcheck-suppress misra-c2012-21.10 ; <time.h> only for struct timespec, the type in which the kernel delivers receive timestamps (SO_TIMESTAMPNS); no time function is used */
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include "can_port_internal.h"

/* Kernel receive buffer: ~ 2 x the frames of the busiest 1 kHz cycle in flight,
 * so a late application drops (and counts) frames instead of reading a backlog
 * of stale feedback. The kernel doubles the value and has a floor; either way the
 * queue is bounded and SO_RXQ_OVFL reports the drops. */
#define RCVBUF_BYTES (16384)

_Static_assert(CRANE_CAN_ERR_FLAG_BIT == CAN_ERR_FLAG, "CAN_ERR_FLAG changed");
_Static_assert(CRANE_CAN_ERRCLASS_BUSOFF == CAN_ERR_BUSOFF, "CAN_ERR_BUSOFF changed");
_Static_assert(CRANE_CAN_ERRCLASS_CRTL == CAN_ERR_CRTL, "CAN_ERR_CRTL changed");
_Static_assert(CRANE_CAN_ERRCLASS_RESTARTED == CAN_ERR_RESTARTED, "CAN_ERR_RESTARTED changed");
_Static_assert(CRANE_CAN_ERRCRTL_RX_PASSIVE == CAN_ERR_CRTL_RX_PASSIVE, "CAN_ERR_CRTL_RX_PASSIVE changed");
_Static_assert(CRANE_CAN_ERRCRTL_ACTIVE == CAN_ERR_CRTL_ACTIVE, "CAN_ERR_CRTL_ACTIVE changed");

static int32_t sys_error(crane_can_port_t *port)
{
    port->last_errno = errno;
    return CRANE_CAN_ERR_SYS;
}

static int32_t sc_open(crane_can_port_t *port, const char *ifname)
{
    const unsigned int ifindex = if_nametoindex(ifname);
    if (ifindex == 0U) {
        port->last_errno = errno;
        return CRANE_CAN_ERR_IFNAME;
    }
    const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
        return sys_error(port);
    }
    port->fd = fd;

    struct can_filter kf[CRANE_CAN_PORT_MAX_FILTERS];
    for (uint32_t i = 0U; i < port->n_filters; i++) {
        /* Matching on EFF and RTR too (value 0) admits only standard data frames. */
        kf[i].can_id = port->filters[i].id;
        kf[i].can_mask = port->filters[i].mask | CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    const can_err_mask_t err_mask = CAN_ERR_MASK;
    const int one = 1;
    const int rcvbuf = RCVBUF_BYTES;
    int rc = 0;
    if (port->n_filters > 0U) {
        rc = setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, kf, (socklen_t)(sizeof(kf[0]) * port->n_filters));
    }
    if (rc == 0) {
        rc = setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, (socklen_t)sizeof(err_mask));
    }
    if (rc == 0) {
        rc = setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, (socklen_t)sizeof(rcvbuf));
    }
    if (rc == 0) {
        rc = setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, (socklen_t)sizeof(one));
    }
    if (rc == 0) {
        rc = setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, (socklen_t)sizeof(one));
    }
    if (rc == 0) {
        struct sockaddr_can addr;
        (void)memset(&addr, 0, sizeof(addr));
        addr.can_family = AF_CAN;
        addr.can_ifindex = (int)ifindex;
        rc = bind(fd, (const struct sockaddr *)&addr, (socklen_t)sizeof(addr)); /* cppcheck-suppress misra-c2012-11.3 ; the socket API takes every address family through struct sockaddr, sockaddr_can is layout-compatible by design */
    }
    if (rc != 0) {
        const int32_t err = sys_error(port);
        (void)close(fd);
        port->fd = -1;
        return err;
    }
    return CRANE_CAN_OK;
}

/* Writes one frame; *again is set when the kernel queue is full. */
static int32_t sc_write(crane_can_port_t *port, const crane_can_frame_t *f, bool *again)
{
    struct can_frame kf;
    (void)memset(&kf, 0, sizeof(kf));
    kf.can_id = f->id;
    if (f->extended) {
        kf.can_id |= CAN_EFF_FLAG;
    }
    if (f->remote) {
        kf.can_id |= CAN_RTR_FLAG;
    }
    kf.len = f->dlc;
    (void)memcpy(kf.data, f->data, f->dlc);
    *again = false;
    const ssize_t n = write(port->fd, &kf, sizeof(kf));
    int32_t rc = CRANE_CAN_OK;
    if (n == (ssize_t)sizeof(kf)) {
        port->counters.tx_frames++;
    /* cppcheck-suppress misra-c2012-22.10 ; write(2) sets errno on failure (n < 0), exactly when it is read; the rule's list covers only ISO C */
    } else if ((n < 0) && ((errno == EAGAIN) || (errno == EWOULDBLOCK) || (errno == ENOBUFS))) {
        *again = true;
    } else {
        rc = sys_error(port);
    }
    return rc;
}

static int32_t sc_flush(crane_can_port_t *port)
{
    crane_can_timed_frame_t tf;
    int32_t rc = CRANE_CAN_OK;
    bool again = false;
    while ((rc == CRANE_CAN_OK) && (!again) && crane_can_queue_peek(&port->txq, &tf)) {
        rc = sc_write(port, &tf.frame, &again);
        if ((rc == CRANE_CAN_OK) && (!again)) {
            crane_can_queue_drop_head(&port->txq);
        }
    }
    return rc;
}

static int32_t sc_send(crane_can_port_t *port, const crane_can_frame_t *f)
{
    int32_t rc = sc_flush(port);
    if (rc != CRANE_CAN_OK) {
        return rc;
    }
    bool again = (port->txq.count > 0U); /* keep order behind the backlog */
    if (!again) {
        rc = sc_write(port, f, &again);
    }
    if ((rc == CRANE_CAN_OK) && again) {
        if (crane_can_queue_push(&port->txq, f, 0U)) {
            port->counters.tx_queued++;
        } else {
            port->counters.tx_dropped++;
            rc = CRANE_CAN_ERR_TX_FULL;
        }
    }
    return rc;
}

static uint64_t timespec_ns(const struct timespec *ts)
{
    return ((uint64_t)ts->tv_sec * 1000000000ULL) + (uint64_t)ts->tv_nsec;
}

static int32_t sc_receive(crane_can_port_t *port, crane_can_frame_t *frame, uint64_t *t_ns)
{
    for (uint32_t budget = 0U; budget < CRANE_CAN_PORT_RX_BUDGET; budget++) {
        struct can_frame kf;
        struct iovec iov = { &kf, sizeof(kf) };
        /* Control buffer aligned for struct cmsghdr, large enough for one
         * timespec and one uint32 drop counter. */
        /* cppcheck-suppress misra-c2012-19.2 ; the union is the POSIX-documented way to align a control-message buffer for struct cmsghdr (cmsg(3)) */
        union {
            struct cmsghdr align;
            uint8_t buf[CMSG_SPACE(sizeof(struct timespec)) + CMSG_SPACE(sizeof(uint32_t))];
            /* cppcheck-suppress misra-c2012-19.2 ; the byte buffer member of the same cmsghdr-aligned union */
        } ctrl;
        struct msghdr mh;
        (void)memset(&mh, 0, sizeof(mh));
        mh.msg_iov = &iov;
        mh.msg_iovlen = 1U;
        mh.msg_control = ctrl.buf;
        mh.msg_controllen = sizeof(ctrl.buf);
        const ssize_t n = recvmsg(port->fd, &mh, MSG_DONTWAIT);
        if (n < 0) {
            /* cppcheck-suppress misra-c2012-22.10 ; recvmsg(2) sets errno when it returns < 0, exactly when it is read */
            return ((errno == EAGAIN) || (errno == EWOULDBLOCK)) ? CRANE_CAN_ERR_AGAIN : sys_error(port);
        }
        if (n != (ssize_t)sizeof(kf)) {
            continue; /* not a classic frame (CAN FD is not enabled): ignore */
        }
        uint64_t stamp = 0U;
        for (struct cmsghdr *c = CMSG_FIRSTHDR(&mh); c != NULL; c = CMSG_NXTHDR(&mh, c)) { /* cppcheck-suppress misra-c2012-11.3 ; CMSG_FIRSTHDR/CMSG_NXTHDR are the POSIX-defined accessors of the control buffer */
            if ((c->cmsg_level == SOL_SOCKET) && (c->cmsg_type == SO_TIMESTAMPNS)) {
                struct timespec ts;
                (void)memcpy(&ts, CMSG_DATA(c), sizeof(ts));
                stamp = timespec_ns(&ts);
            } else if ((c->cmsg_level == SOL_SOCKET) && (c->cmsg_type == SO_RXQ_OVFL)) {
                uint32_t drops = 0U;
                (void)memcpy(&drops, CMSG_DATA(c), sizeof(drops));
                port->counters.rx_dropped = drops; /* cumulative count kept by the kernel */
            } else {
                /* other control messages are not requested */
            }
        }
        if ((kf.can_id & CAN_ERR_FLAG) != 0U) {
            uint8_t data[CRANE_CAN_MAX_DLC] = { 0 };
            (void)memcpy(data, kf.data, sizeof(data));
            (void)crane_can_port_apply_error_frame(port, kf.can_id & CAN_ERR_MASK, data);
            continue;
        }
        crane_can_frame_t f;
        (void)memset(&f, 0, sizeof(f));
        f.extended = ((kf.can_id & CAN_EFF_FLAG) != 0U);
        f.remote = ((kf.can_id & CAN_RTR_FLAG) != 0U);
        f.id = kf.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
        f.dlc = (kf.len > CRANE_CAN_MAX_DLC) ? (uint8_t)CRANE_CAN_MAX_DLC : kf.len;
        (void)memcpy(f.data, kf.data, f.dlc);
        *frame = f;
        if (t_ns != NULL) {
            *t_ns = stamp;
        }
        port->counters.rx_frames++;
        return CRANE_CAN_OK;
    }
    return CRANE_CAN_ERR_AGAIN; /* budget spent on error frames: come back next cycle */
}

static int32_t sc_poll(crane_can_port_t *port, int32_t timeout_ms, bool *readable)
{
    struct pollfd pfd;
    pfd.fd = port->fd;
    pfd.events = (short)((port->txq.count > 0U) ? (POLLIN | POLLOUT) : POLLIN);
    pfd.revents = 0;
    const int n = poll(&pfd, 1U, (timeout_ms < 0) ? -1 : (int)timeout_ms);
    if (n < 0) {
        /* cppcheck-suppress misra-c2012-22.10 ; poll(2) sets errno when it returns < 0, exactly when it is read */
        if (errno == EINTR) {
            *readable = false;
            return CRANE_CAN_OK;
        }
        return sys_error(port);
    }
    if ((pfd.revents & POLLOUT) != 0) {
        const int32_t rc = sc_flush(port);
        if (rc != CRANE_CAN_OK) {
            return rc;
        }
    }
    if ((pfd.revents & (POLLERR | POLLNVAL)) != 0) {
        port->last_errno = EIO;
        return CRANE_CAN_ERR_SYS;
    }
    *readable = ((pfd.revents & POLLIN) != 0);
    return CRANE_CAN_OK;
}

/* ---- public, backend-independent -------------------------------------------------- */

int32_t crane_can_port_open(crane_can_port_t *port, const char *ifname, const crane_can_filter_t *filters,
                            uint32_t n_filters)
{
    if ((port == NULL) || (ifname == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    const size_t len = strnlen(ifname, CRANE_CAN_PORT_IFNAME_LEN);
    if ((len == 0U) || (len >= CRANE_CAN_PORT_IFNAME_LEN) || (!crane_can_port_filters_valid(filters, n_filters))) {
        return CRANE_CAN_ERR_ARG;
    }
    crane_can_port_reset(port);
    (void)memcpy(port->ifname, ifname, len + 1U);
    for (uint32_t i = 0U; i < n_filters; i++) {
        port->filters[i] = filters[i];
    }
    port->n_filters = n_filters;
    const int32_t rc = sc_open(port, ifname);
    if (rc == CRANE_CAN_OK) {
        port->backend = CRANE_CAN_BACKEND_SOCKETCAN;
    }
    return rc;
}

int32_t crane_can_port_send(crane_can_port_t *port, const crane_can_frame_t *frame)
{
    if ((port == NULL) || (frame == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    if (port->backend == CRANE_CAN_BACKEND_CLOSED) {
        return CRANE_CAN_ERR_CLOSED;
    }
    if (!crane_can_port_frame_valid(frame)) {
        return CRANE_CAN_ERR_ARG;
    }
    if (port->state == CRANE_CAN_STATE_BUS_OFF) {
        /* The controller is off the bus; queueing would send stale setpoints
         * after the restart. The caller's safety reaction decides what next. */
        port->counters.tx_dropped++;
        return CRANE_CAN_ERR_BUS_OFF;
    }
    return (port->backend == CRANE_CAN_BACKEND_SOCKETCAN) ? sc_send(port, frame) : crane_can_mem_send(port, frame);
}

int32_t crane_can_port_receive(crane_can_port_t *port, crane_can_frame_t *frame, uint64_t *t_ns)
{
    if ((port == NULL) || (frame == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    int32_t rc;
    switch (port->backend) {
    case CRANE_CAN_BACKEND_SOCKETCAN: rc = sc_receive(port, frame, t_ns); break;
    case CRANE_CAN_BACKEND_MEMORY: rc = crane_can_mem_receive(port, frame, t_ns); break;
    default: rc = CRANE_CAN_ERR_CLOSED; break;
    }
    return rc;
}

int32_t crane_can_port_poll(crane_can_port_t *port, int32_t timeout_ms, bool *readable)
{
    if ((port == NULL) || (readable == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    *readable = false;
    int32_t rc;
    switch (port->backend) {
    case CRANE_CAN_BACKEND_SOCKETCAN: rc = sc_poll(port, timeout_ms, readable); break;
    case CRANE_CAN_BACKEND_MEMORY: rc = crane_can_mem_poll(port, readable); break;
    default: rc = CRANE_CAN_ERR_CLOSED; break;
    }
    return rc;
}

int32_t crane_can_port_state(const crane_can_port_t *port, crane_can_state_t *state)
{
    if ((port == NULL) || (state == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    if (port->backend == CRANE_CAN_BACKEND_CLOSED) {
        return CRANE_CAN_ERR_CLOSED;
    }
    *state = port->state;
    return CRANE_CAN_OK;
}

int32_t crane_can_port_counters(const crane_can_port_t *port, crane_can_port_counters_t *counters)
{
    if ((port == NULL) || (counters == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    *counters = port->counters;
    return CRANE_CAN_OK;
}

int32_t crane_can_port_close(crane_can_port_t *port)
{
    if (port == NULL) {
        return CRANE_CAN_ERR_NULL;
    }
    if ((port->backend == CRANE_CAN_BACKEND_SOCKETCAN) && (port->fd >= 0)) {
        (void)close(port->fd);
    }
    port->fd = -1;
    port->backend = CRANE_CAN_BACKEND_CLOSED;
    return CRANE_CAN_OK;
}

const char *crane_can_state_name(crane_can_state_t state)
{
    const char *name;
    switch (state) {
    case CRANE_CAN_STATE_ERROR_ACTIVE: name = "ERROR_ACTIVE"; break;
    case CRANE_CAN_STATE_ERROR_WARNING: name = "ERROR_WARNING"; break;
    case CRANE_CAN_STATE_ERROR_PASSIVE: name = "ERROR_PASSIVE"; break;
    case CRANE_CAN_STATE_BUS_OFF: name = "BUS_OFF"; break;
    default: name = "INVALID"; break;
    }
    return name;
}
