/* crane-can-tool: the C codec and port on a real interface, for interop tests
 * and for a human at a bus. `crane-can-tool --help` describes the subcommands and
 * lists every message with its signals, from the generated catalogue.
 * Exit: 0 ok, 1 a send/encode/open failed, 2 usage (the offending argument is named).
 */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cranecan/can_port.h"
#include "cranecan/codec.h"

#define TOOL "crane-can-tool"

static void help(FILE *to)
{
    (void)fprintf(to,
        "usage: " TOOL " COMMAND ARGS...   (" TOOL " --help: this text)\n"
        "\n"
        "commands:\n"
        "  send IFACE MESSAGE [Signal=value ...] [--count N] [--period-ms P]\n"
        "      encode MESSAGE from physical values with the C codec (E2E counter and CRC filled in)\n"
        "      and send it N times (default 1) every P ms (default 10), the counter advancing.\n"
        "  recv IFACE [--count N] [--timeout-ms T] [--filter ID ...]\n"
        "      receive through crane_can_port, decode and check every frame; print one JSON object\n"
        "      per frame, then a summary with the codec's reject counters and the port's counters.\n"
        "      Stops after N frames or T ms (default 5000); prints READY on stderr once bound.\n"
        "  encode MESSAGE [Signal=value ...] [--count N]\n"
        "      print the encoded frames as ID#HEX (cansend syntax); no bus needed.\n"
        "  decode ID#HEX ...\n"
        "      decode and check frames through one receive context (E2E counters matter).\n"
        "  list\n"
        "      print the catalogue (identifier, name, DLC, sender, cycle, E2E).\n"
        "\n"
        "IFACE is a SocketCAN interface (vcan0, can0). A signal left out is 0 (or the nearest end of\n"
        "its range); Valid defaults to 1 and NmtState to 5 (operational). Messages and signals\n"
        "(can/crane.dbc):\n");
    for (uint32_t i = 0U; i < (uint32_t)CRANE_MSG_COUNT; i++) {
        const crane_msg_info_t *m = &crane_catalogue[i];
        (void)fprintf(to, "  %-18s 0x%03" PRIX32 "", m->name, m->id);
        for (uint32_t k = 0U; k < m->n_signals; k++) {
            const crane_signal_info_t *sg = &crane_catalogue_signals[m->first_signal + k];
            (void)fprintf(to, " %s[%.10g..%.10g%s%s]", sg->name, sg->minimum, sg->maximum, (sg->unit[0] != '\0') ? " " : "",
                          sg->unit);
        }
        (void)fprintf(to, "\n");
    }
}

/* A usage error: one line naming what is wrong, exit status 2. */
static int usage_error(const char *what, const char *arg)
{
    (void)fprintf(stderr, TOOL ": %s%s%s (see " TOOL " --help)\n", what, (arg != NULL) ? " " : "",
                  (arg != NULL) ? arg : "");
    return 2;
}

static uint64_t now_ms(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return ((uint64_t)ts.tv_sec * 1000U) + ((uint64_t)ts.tv_nsec / 1000000U);
}

static const crane_signal_info_t *signal_of(const crane_msg_info_t *m, const char *name, size_t len)
{
    for (uint32_t k = 0U; k < m->n_signals; k++) {
        const crane_signal_info_t *sg = &crane_catalogue_signals[m->first_signal + k];
        if ((strlen(sg->name) == len) && (strncmp(sg->name, name, len) == 0)) {
            return sg;
        }
    }
    return NULL;
}

/* The value of a signal nobody named: 0 where the DBC range allows it, else the nearest end. */
static double default_value(const crane_signal_info_t *sg)
{
    double v = 0.0;
    if (strcmp(sg->name, "Valid") == 0) {
        v = 1.0;
    } else if (strcmp(sg->name, "NmtState") == 0) {
        v = 5.0; /* CiA 301 operational */
    } else {
        v = fmin(fmax(v, sg->minimum), sg->maximum);
    }
    return v;
}

static int parse_long(const char *opt, const char *text, long lo, long hi, long *out)
{
    char *end = NULL;
    errno = 0;
    const long v = strtol(text, &end, 0);
    if ((end == text) || (*end != '\0') || (errno != 0) || (v < lo) || (v > hi)) {
        (void)fprintf(stderr, TOOL ": %s: '%s' is not an integer in [%ld, %ld] (see " TOOL " --help)\n", opt, text,
                      lo, hi);
        return 2;
    }
    *out = v;
    return 0;
}

/* What send and encode share: MESSAGE [Signal=value ...] and the options. */
typedef struct {
    crane_msg_t msg;
    double values[CRANE_CAN_MAX_DLC * 8U];
    long count;
    long period_ms;
} frame_args_t;

static int parse_frame_args(int argc, char **argv, int first, bool with_period, frame_args_t *a)
{
    if (first >= argc) {
        return usage_error("missing MESSAGE", NULL);
    }
    const char *name = argv[first];
    a->msg = CRANE_MSG_COUNT;
    for (uint32_t i = 0U; i < (uint32_t)CRANE_MSG_COUNT; i++) {
        if (strcmp(crane_catalogue[i].name, name) == 0) {
            a->msg = (crane_msg_t)i;
        }
    }
    if (a->msg == CRANE_MSG_COUNT) {
        return usage_error("unknown message", name);
    }
    const crane_msg_info_t *m = &crane_catalogue[a->msg];
    for (uint32_t k = 0U; k < m->n_signals; k++) {
        a->values[k] = default_value(&crane_catalogue_signals[m->first_signal + k]);
    }
    a->count = 1;
    a->period_ms = 10;
    for (int i = first + 1; i < argc; i += 1) {
        const char *arg = argv[i];
        const char *eq = strchr(arg, '=');
        int rc = 0;
        if ((strcmp(arg, "--count") == 0) || (with_period && (strcmp(arg, "--period-ms") == 0))) {
            if ((i + 1) >= argc) {
                return usage_error("missing value of", arg);
            }
            rc = (arg[2] == 'c') ? parse_long(arg, argv[i + 1], 0, 1000000000L, &a->count)
                                 : parse_long(arg, argv[i + 1], 0, 3600000L, &a->period_ms);
            i += 1; /* the option's value */
        } else if (strncmp(arg, "--", 2U) == 0) {
            rc = usage_error("unknown option", arg);
        } else if (eq == NULL) {
            rc = usage_error("expected Signal=value, got", arg);
        } else {
            const crane_signal_info_t *sg = signal_of(m, arg, (size_t)(eq - arg));
            char *end = NULL;
            const double v = strtod(&eq[1], &end);
            if (sg == NULL) {
                (void)fprintf(stderr, TOOL ": %s has no signal '%.*s' (see " TOOL " --help)\n", m->name,
                              (int)(eq - arg), arg);
                rc = 2;
            } else if ((end == &eq[1]) || (*end != '\0')) {
                (void)fprintf(stderr, TOOL ": %s.%s: '%s' is not a number\n", m->name, sg->name, &eq[1]);
                rc = 2;
            } else {
                a->values[sg - &crane_catalogue_signals[m->first_signal]] = v;
            }
        }
        if (rc != 0) {
            return rc;
        }
    }
    return 0;
}

/* An interface that cannot be opened: say which, why and what to do about it. */
static int open_failed(const char *iface, int32_t rc, int err)
{
    static const char hint[] =
        "On a host with CAN support create it with 'sudo modprobe vcan && sudo ip link add dev %s type vcan && "
        "sudo ip link set up %s', or run inside the project's VM: tools/vcan-vm/with-vcan.sh " TOOL " ...\n";
    if (rc == CRANE_CAN_ERR_IFNAME) {
        (void)fprintf(stderr, TOOL ": no CAN interface '%s' on this host. ", iface);
        (void)fprintf(stderr, hint, iface, iface);
    } else if ((rc == CRANE_CAN_ERR_ARG) && (strlen(iface) >= CRANE_CAN_PORT_IFNAME_LEN)) {
        (void)fprintf(stderr, TOOL ": interface name '%s' is longer than %u characters\n", iface,
                      CRANE_CAN_PORT_IFNAME_LEN - 1U);
    } else if ((rc == CRANE_CAN_ERR_SYS) && (err == EAFNOSUPPORT)) {
        (void)fprintf(stderr, TOOL ": cannot open '%s': this kernel has no SocketCAN (%s). ", iface, strerror(err));
        (void)fprintf(stderr, hint, iface, iface);
    } else {
        (void)fprintf(stderr, TOOL ": cannot open CAN interface '%s': %s (%s)\n", iface, crane_can_strerror(rc),
                      (err != 0) ? strerror(err) : "no system error");
    }
    return 1;
}

static int32_t encode(crane_tx_t *tx, const frame_args_t *a, crane_can_frame_t *f)
{
    return crane_encode_values(tx, a->msg, a->values, crane_catalogue[a->msg].n_signals, f);
}

static int cmd_send(int argc, char **argv)
{
    if (argc < 3) {
        return usage_error("send: missing IFACE", NULL);
    }
    frame_args_t a;
    const int prc = parse_frame_args(argc, argv, 3, true, &a);
    if (prc != 0) {
        return prc;
    }
    crane_can_port_t port;
    int32_t rc = crane_can_port_open(&port, argv[2], NULL, 0U);
    if (rc != CRANE_CAN_OK) {
        return open_failed(argv[2], rc, port.last_errno);
    }
    crane_tx_t tx;
    (void)crane_tx_init(&tx);
    int status = 0;
    for (long k = 0; (k < a.count) && (status == 0); k++) {
        crane_can_frame_t f;
        rc = encode(&tx, &a, &f);
        if (rc == CRANE_CAN_OK) {
            rc = crane_can_port_send(&port, &f);
        }
        if (rc != CRANE_CAN_OK) {
            (void)fprintf(stderr, "send %s: %s%s%s\n", argv[3], crane_can_strerror(rc),
                          (tx.bad_signal != NULL) ? " signal " : "", (tx.bad_signal != NULL) ? tx.bad_signal : "");
            status = 1;
        } else if ((k + 1) < a.count) {
            const struct timespec ts = { a.period_ms / 1000, (a.period_ms % 1000) * 1000000L };
            (void)nanosleep(&ts, NULL);
        } else {
            /* last frame sent */
        }
    }
    bool readable = false;
    (void)crane_can_port_poll(&port, 0, &readable); /* flush any backlog */
    (void)crane_can_port_close(&port);
    return status;
}

/* {"Signal":value,...} in DBC order: integers as integers, physical values to 17 digits. */
static void print_values(const crane_decoded_t *d)
{
    const crane_msg_info_t *m = crane_catalogue_info(d->msg);
    double v[CRANE_CAN_MAX_DLC * 8U];
    if ((m == NULL) || (crane_decoded_values(d, v, m->n_signals) != CRANE_CAN_OK)) {
        (void)printf("{}");
        return;
    }
    (void)printf("{");
    for (uint32_t k = 0U; k < m->n_signals; k++) {
        const crane_signal_info_t *sg = &crane_catalogue_signals[m->first_signal + k];
        (void)printf((sg->unit[0] != '\0') ? "%s\"%s\":%.17g" : "%s\"%s\":%.0f", (k > 0U) ? "," : "", sg->name, v[k]);
    }
    (void)printf("}");
}

/* One JSON object per frame: identifier, codec verdict, E2E status, values. */
static void print_frame(crane_rx_t *rx, const crane_can_frame_t *f, uint64_t t_ns)
{
    crane_decoded_t d;
    (void)memset(&d, 0, sizeof(d));
    const int32_t drc = crane_decode_any(rx, f, &d);
    const bool known = (drc != CRANE_CAN_ERR_UNKNOWN_ID) && (drc != CRANE_CAN_ERR_FORMAT);
    const crane_msg_info_t *info = known ? crane_catalogue_info(d.msg) : NULL;
    (void)printf("{\"id\":%" PRIu32 ",\"dlc\":%u,\"t_ns\":%" PRIu64 ",\"msg\":\"%s\",\"rc\":\"%s\"", f->id,
                 f->dlc, t_ns, (info != NULL) ? info->name : "", crane_can_strerror(drc));
    if ((info != NULL) && info->e2e && (f->dlc == info->dlc)) {
        (void)printf(",\"e2e\":\"%s\"", crane_e2e_status_name(rx->last_e2e));
    }
    if ((drc == CRANE_CAN_ERR_RANGE) && (rx->bad_signal != NULL)) {
        (void)printf(",\"bad_signal\":\"%s\"", rx->bad_signal);
    }
    if (drc == CRANE_CAN_OK) {
        (void)printf(",\"values\":");
        print_values(&d);
    }
    (void)printf("}\n");
}

static int hexval(char c)
{
    int v = -1;
    if ((c >= '0') && (c <= '9')) {
        v = c - '0';
    } else if ((c >= 'a') && (c <= 'f')) {
        v = (c - 'a') + 10;
    } else if ((c >= 'A') && (c <= 'F')) {
        v = (c - 'A') + 10;
    } else {
        /* not a hex digit */
    }
    return v;
}

/* crane-can-tool encode MESSAGE [Sig=val ...] [--count N]: frames as ID#HEX lines. */
static int cmd_encode(int argc, char **argv)
{
    frame_args_t a;
    const int prc = parse_frame_args(argc, argv, 2, false, &a);
    if (prc != 0) {
        return prc;
    }
    crane_tx_t tx;
    (void)crane_tx_init(&tx);
    for (long k = 0; k < a.count; k++) {
        crane_can_frame_t f;
        const int32_t rc = encode(&tx, &a, &f);
        if (rc != CRANE_CAN_OK) {
            (void)printf("ERROR %s %s\n", crane_can_strerror(rc), (tx.bad_signal != NULL) ? tx.bad_signal : "-");
            return 1;
        }
        (void)printf("%03" PRIX32 "#", f.id);
        for (uint8_t b = 0U; b < f.dlc; b++) {
            (void)printf("%02X", f.data[b]);
        }
        (void)printf("\n");
    }
    return 0;
}

/* crane-can-tool decode ID#HEX ...: decodes a sequence through one receive context. */
static int cmd_decode(int argc, char **argv)
{
    crane_rx_t rx;
    (void)crane_rx_init(&rx, NULL);
    for (int i = 2; i < argc; i++) {
        crane_can_frame_t f;
        (void)memset(&f, 0, sizeof(f));
        char *rest = NULL;
        f.id = (uint32_t)strtoul(argv[i], &rest, 16);
        if ((rest == argv[i]) || (rest == NULL) || (*rest != '#')) {
            return usage_error("decode: expected ID#HEX (e.g. 182#00), got", argv[i]);
        }
        rest++;
        if (*rest == 'R') {
            f.remote = true;
            rest++;
        }
        f.extended = (f.id > 0x7FFU);
        size_t n = 0U;
        while ((rest[0] != '\0') && (rest[1] != '\0') && (n < CRANE_CAN_MAX_DLC)) {
            const int hi = hexval(rest[0]);
            const int lo = hexval(rest[1]);
            if ((hi < 0) || (lo < 0)) {
                return usage_error("decode: not a hex byte string:", argv[i]);
            }
            f.data[n] = (uint8_t)((hi * 16) + lo);
            n++;
            rest = &rest[2];
        }
        f.dlc = (uint8_t)n;
        print_frame(&rx, &f, 0U);
    }
    return 0;
}

static int cmd_recv(int argc, char **argv)
{
    if (argc < 3) {
        return usage_error("recv: missing IFACE", NULL);
    }
    long count = -1;
    long timeout_ms = 5000;
    crane_can_filter_t filters[CRANE_CAN_PORT_MAX_FILTERS];
    uint32_t n_filters = 0U;
    for (int i = 3; i < argc; i += 2) { /* every argument is an option with its value */
        const char *opt = argv[i];
        long v = 0;
        int prc = 0;
        if ((strcmp(opt, "--count") != 0) && (strcmp(opt, "--timeout-ms") != 0) && (strcmp(opt, "--filter") != 0)) {
            return usage_error((strncmp(opt, "--", 2U) == 0) ? "unknown option" : "unexpected argument", opt);
        }
        if ((i + 1) >= argc) {
            return usage_error("missing value of", opt);
        }
        if (strcmp(opt, "--count") == 0) {
            prc = parse_long(opt, argv[i + 1], 0, 1000000000L, &count);
        } else if (strcmp(opt, "--timeout-ms") == 0) {
            prc = parse_long(opt, argv[i + 1], 0, 86400000L, &timeout_ms);
        } else if (n_filters >= CRANE_CAN_PORT_MAX_FILTERS) {
            (void)fprintf(stderr, TOOL ": --filter %s: at most %u filters\n", argv[i + 1], CRANE_CAN_PORT_MAX_FILTERS);
            return 2;
        } else {
            prc = parse_long(opt, argv[i + 1], 0, 0x7FF, &v);
            filters[n_filters].id = (uint32_t)v;
            filters[n_filters].mask = 0x7FFU;
            n_filters++;
        }
        if (prc != 0) {
            return prc;
        }
    }
    crane_can_port_t port;
    int32_t rc = crane_can_port_open(&port, argv[2], filters, n_filters);
    if (rc != CRANE_CAN_OK) {
        return open_failed(argv[2], rc, port.last_errno);
    }
    (void)fprintf(stderr, "READY\n");
    (void)fflush(stderr);
    crane_rx_t rx;
    (void)crane_rx_init(&rx, NULL);
    const uint64_t deadline = now_ms() + (uint64_t)timeout_ms;
    long got = 0;
    while (((count < 0) || (got < count)) && (now_ms() < deadline)) {
        bool readable = false;
        rc = crane_can_port_poll(&port, 20, &readable);
        while ((rc == CRANE_CAN_OK) && readable && ((count < 0) || (got < count))) {
            crane_can_frame_t f;
            uint64_t t_ns = 0U;
            rc = crane_can_port_receive(&port, &f, &t_ns);
            if (rc == CRANE_CAN_ERR_AGAIN) {
                rc = CRANE_CAN_OK;
                readable = false;
                continue;
            }
            if (rc != CRANE_CAN_OK) {
                break;
            }
            got++;
            print_frame(&rx, &f, t_ns);
        }
    }
    const crane_rx_counters_t *c = &rx.counters;
    crane_can_port_counters_t pc;
    crane_can_state_t st = CRANE_CAN_STATE_ERROR_ACTIVE;
    (void)crane_can_port_counters(&port, &pc);
    (void)crane_can_port_state(&port, &st);
    (void)printf("{\"summary\":{\"received\":%ld,\"accepted\":%" PRIu32 ",\"unknown_id\":%" PRIu32
                 ",\"wrong_format\":%" PRIu32 ",\"wrong_dlc\":%" PRIu32 ",\"wrong_crc\":%" PRIu32
                 ",\"repeated\":%" PRIu32 ",\"wrong_sequence\":%" PRIu32 ",\"out_of_range\":%" PRIu32
                 ",\"lost\":%" PRIu32 "},",
                 got, c->accepted, c->unknown_id, c->wrong_format, c->wrong_dlc, c->wrong_crc, c->repeated,
                 c->wrong_sequence, c->out_of_range, c->lost);
    (void)printf("\"port\":{\"state\":\"%s\",\"rx_frames\":%" PRIu64 ",\"rx_dropped\":%" PRIu64
                 ",\"error_frames\":%" PRIu64 ",\"bus_off\":%" PRIu64 ",\"error_passive\":%" PRIu64
                 ",\"error_warning\":%" PRIu64 ",\"restarts\":%" PRIu64 "}}\n",
                 crane_can_state_name(st), pc.rx_frames, pc.rx_dropped, pc.error_frames, pc.bus_off,
                 pc.error_passive, pc.error_warning, pc.restarts);
    (void)crane_can_port_close(&port);
    return 0;
}

int main(int argc, char **argv)
{
    int rc;
    if (argc < 2) {
        rc = usage_error("missing COMMAND", NULL);
    } else if ((strcmp(argv[1], "--help") == 0) || (strcmp(argv[1], "-h") == 0) || (strcmp(argv[1], "help") == 0)) {
        help(stdout);
        rc = 0;
    } else if (strcmp(argv[1], "send") == 0) {
        rc = cmd_send(argc, argv);
    } else if (strcmp(argv[1], "recv") == 0) {
        rc = cmd_recv(argc, argv);
    } else if (strcmp(argv[1], "encode") == 0) {
        rc = cmd_encode(argc, argv);
    } else if (strcmp(argv[1], "decode") == 0) {
        rc = cmd_decode(argc, argv);
    } else if (strcmp(argv[1], "list") == 0) {
        for (int i = 0; i < (int)CRANE_MSG_COUNT; i++) {
            const crane_msg_info_t *m = &crane_catalogue[i];
            (void)printf("0x%03" PRIX32 " %-18s dlc %u  %-8s cycle %4u ms  e2e %s data_id 0x%04X\n", m->id, m->name,
                         m->dlc, m->sender, m->cycle_ms, m->e2e ? "yes" : "no ", m->data_id);
        }
        rc = 0;
    } else {
        rc = usage_error((strncmp(argv[1], "-", 1U) == 0) ? "unknown option" : "unknown command", argv[1]);
    }
    return rc;
}
