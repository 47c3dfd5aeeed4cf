/* crane-can-tool: the C codec and port on a real interface, for interop tests
 * and for a human at a bus.
 *
 *   crane-can-tool send IFACE MESSAGE [Signal=value ...] [--count N] [--period-ms P]
 *       encodes MESSAGE (DBC name) from physical values with the C codec (E2E
 *       counter and CRC filled in) and sends it N times (counter advancing).
 *   crane-can-tool recv IFACE [--count N] [--timeout-ms T] [--filter ID ...]
 *       receives through crane_can_port, decodes and checks every frame with the
 *       C codec, prints one JSON object per data frame, then a summary object
 *       with the codec's reject counters and the port's state and counters.
 *       Prints "READY" on stderr once the socket is bound.
 *   crane-can-tool encode MESSAGE [Signal=value ...] [--count N]
 *       prints the encoded frames as ID#HEX (cansend syntax), no bus needed.
 *   crane-can-tool decode ID#HEX ...
 *       decodes and checks frames (one receive context, so E2E counters matter).
 *   crane-can-tool list
 *       prints the catalogue.
 * Exit: 0 ok, 1 a send failed, 2 usage.
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cranecan/can_port.h"
#include "cranecan/codec.h"

static int usage(void)
{
    (void)fprintf(stderr, "usage: crane-can-tool send IFACE MESSAGE [Sig=val ...] [--count N] [--period-ms P]\n"
                          "       crane-can-tool recv IFACE [--count N] [--timeout-ms T] [--filter ID ...]\n"
                          "       crane-can-tool encode MESSAGE [Sig=val ...] [--count N]\n"
                          "       crane-can-tool decode ID#HEX ...\n"
                          "       crane-can-tool list\n");
    return 2;
}

static uint64_t now_ms(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return ((uint64_t)ts.tv_sec * 1000U) + ((uint64_t)ts.tv_nsec / 1000000U);
}

/* Looks up "Name=value" in argv[first..argc); returns the default when absent. */
static double arg_value(int argc, char **argv, int first, const char *name, double dflt)
{
    const size_t n = strlen(name);
    for (int i = first; i < argc; i++) {
        if ((strncmp(argv[i], name, n) == 0) && (argv[i][n] == '=')) {
            return strtod(&argv[i][n + 1U], NULL);
        }
    }
    return dflt;
}

static int find_msg(const char *name, crane_msg_t *msg)
{
    for (int i = 0; i < (int)CRANE_MSG_COUNT; i++) {
        if (strcmp(crane_catalogue[i].name, name) == 0) {
            *msg = (crane_msg_t)i;
            return 0;
        }
    }
    return -1;
}

static int32_t encode(crane_tx_t *tx, crane_msg_t msg, int argc, char **argv, int first, crane_can_frame_t *f)
{
    const crane_msg_info_t *info = crane_catalogue_info(msg);
    int32_t rc;
    if (msg == CRANE_MSG_COMMAND) {
        crane_command_t v = { (uint8_t)arg_value(argc, argv, first, "Mode", 0.0),
                              arg_value(argc, argv, first, "Enable", 0.0) != 0.0,
                              arg_value(argc, argv, first, "FaultReset", 0.0) != 0.0,
                              arg_value(argc, argv, first, "BrakeRelease", 0.0) != 0.0,
                              (uint8_t)arg_value(argc, argv, first, "Phase", 0.0),
                              (uint16_t)arg_value(argc, argv, first, "Tick", 0.0) };
        rc = crane_encode_command(tx, &v, f);
    } else if (msg == CRANE_MSG_TROLLEY_SETPOINT) {
        crane_trolley_setpoint_t v = { arg_value(argc, argv, first, "Force", 0.0) };
        rc = crane_encode_trolley_setpoint(tx, &v, f);
    } else if ((msg == CRANE_MSG_SLEW_SETPOINT) || (msg == CRANE_MSG_LUFF_SETPOINT)) {
        crane_torque_setpoint_t v = { arg_value(argc, argv, first, "Torque", 0.0) };
        rc = crane_encode_torque_setpoint(tx, msg, &v, f);
    } else if (msg == CRANE_MSG_HOIST_SETPOINT) {
        crane_hoist_setpoint_t v = { (uint8_t)arg_value(argc, argv, first, "Mode", 0.0),
                                     arg_value(argc, argv, first, "Length", 0.0),
                                     arg_value(argc, argv, first, "Speed", 0.0) };
        rc = crane_encode_hoist_setpoint(tx, &v, f);
    } else if ((msg >= CRANE_MSG_TROLLEY_FEEDBACK) && (msg <= CRANE_MSG_HOIST_FEEDBACK)) {
        const bool rot = (msg == CRANE_MSG_SLEW_FEEDBACK) || (msg == CRANE_MSG_LUFF_FEEDBACK);
        const bool hoist = (msg == CRANE_MSG_HOIST_FEEDBACK);
        crane_axis_feedback_t v = {
            arg_value(argc, argv, first, rot ? "Angle" : (hoist ? "Length" : "Position"), 0.0),
            arg_value(argc, argv, first, rot ? "Rate" : (hoist ? "Speed" : "Velocity"), 0.0) };
        rc = crane_encode_axis_feedback(tx, msg, &v, f);
    } else if (msg == CRANE_MSG_ROPE_ANGLE) {
        crane_rope_angle_t v = { arg_value(argc, argv, first, "Valid", 1.0) != 0.0,
                                 arg_value(argc, argv, first, "AngleX", 0.0),
                                 arg_value(argc, argv, first, "AngleY", 0.0) };
        rc = crane_encode_rope_angle(tx, &v, f);
    } else if ((msg >= CRANE_MSG_TROLLEY_STATUS) && (msg <= CRANE_MSG_HOIST_STATUS)) {
        crane_drive_status_t v = { (uint16_t)arg_value(argc, argv, first, "StatusWord", 0.0),
                                   (int8_t)arg_value(argc, argv, first, "ModeDisplay", 0.0),
                                   (uint16_t)arg_value(argc, argv, first, "ErrorCode", 0.0) };
        rc = crane_encode_drive_status(tx, msg, &v, f);
    } else if (msg == CRANE_MSG_SYNC) {
        rc = crane_encode_sync((uint8_t)arg_value(argc, argv, first, "SyncCounter", 1.0), f);
    } else if ((msg >= CRANE_MSG_HEARTBEAT_CTRL) && (msg <= CRANE_MSG_HEARTBEAT_ROPE_SENS)) {
        rc = crane_encode_heartbeat(msg, (uint8_t)arg_value(argc, argv, first, "NmtState", 5.0), f);
    } else {
        crane_emcy_t v = { (uint16_t)arg_value(argc, argv, first, "ErrorCode", 0.0),
                           (uint8_t)arg_value(argc, argv, first, "ErrorRegister", 0.0),
                           (uint16_t)arg_value(argc, argv, first, "CraneFault", 0.0),
                           (uint32_t)arg_value(argc, argv, first, "Detail", 0.0) };
        rc = crane_encode_emcy(msg, &v, f);
    }
    (void)info;
    return rc;
}

static int cmd_send(int argc, char **argv)
{
    if (argc < 4) {
        return usage();
    }
    crane_msg_t msg = CRANE_MSG_COUNT;
    if (find_msg(argv[3], &msg) != 0) {
        (void)fprintf(stderr, "unknown message %s\n", argv[3]);
        return 2;
    }
    long count = 1;
    long period_ms = 10;
    for (int i = 4; i < (argc - 1); i++) {
        if (strcmp(argv[i], "--count") == 0) {
            count = strtol(argv[i + 1], NULL, 0);
        } else if (strcmp(argv[i], "--period-ms") == 0) {
            period_ms = strtol(argv[i + 1], NULL, 0);
        } else {
            /* a Signal=value argument */
        }
    }
    crane_can_port_t port;
    int32_t rc = crane_can_port_open(&port, argv[2], NULL, 0U);
    if (rc != CRANE_CAN_OK) {
        (void)fprintf(stderr, "open %s: %s (errno %d)\n", argv[2], crane_can_strerror(rc), port.last_errno);
        return 1;
    }
    crane_tx_t tx;
    (void)crane_tx_init(&tx);
    int status = 0;
    for (long k = 0; (k < count) && (status == 0); k++) {
        crane_can_frame_t f;
        rc = encode(&tx, msg, argc, argv, 4, &f);
        if (rc == CRANE_CAN_OK) {
            rc = crane_can_port_send(&port, &f);
        }
        if (rc != CRANE_CAN_OK) {
            (void)fprintf(stderr, "send %s: %s%s%s\n", argv[3], crane_can_strerror(rc),
                          (tx.bad_signal != NULL) ? " signal " : "", (tx.bad_signal != NULL) ? tx.bad_signal : "");
            status = 1;
        } else if ((k + 1) < count) {
            const struct timespec ts = { period_ms / 1000, (period_ms % 1000) * 1000000L };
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

static void print_values(const crane_decoded_t *d)
{
    const crane_msg_t m = d->msg;
    if (m == CRANE_MSG_COMMAND) {
        (void)printf("{\"Mode\":%u,\"Enable\":%d,\"FaultReset\":%d,\"BrakeRelease\":%d,\"Phase\":%u,\"Tick\":%u}",
                     d->command.mode, d->command.enable ? 1 : 0, d->command.fault_reset ? 1 : 0,
                     d->command.brake_release ? 1 : 0, d->command.phase, d->command.tick);
    } else if (m == CRANE_MSG_TROLLEY_SETPOINT) {
        (void)printf("{\"Force\":%.17g}", d->trolley_setpoint.force_n);
    } else if ((m == CRANE_MSG_SLEW_SETPOINT) || (m == CRANE_MSG_LUFF_SETPOINT)) {
        (void)printf("{\"Torque\":%.17g}", d->torque_setpoint.torque_nm);
    } else if (m == CRANE_MSG_HOIST_SETPOINT) {
        (void)printf("{\"Mode\":%u,\"Length\":%.17g,\"Speed\":%.17g}", d->hoist_setpoint.mode,
                     d->hoist_setpoint.length_m, d->hoist_setpoint.speed_mps);
    } else if ((m >= CRANE_MSG_TROLLEY_FEEDBACK) && (m <= CRANE_MSG_HOIST_FEEDBACK)) {
        const bool rot = (m == CRANE_MSG_SLEW_FEEDBACK) || (m == CRANE_MSG_LUFF_FEEDBACK);
        const bool hoist = (m == CRANE_MSG_HOIST_FEEDBACK);
        (void)printf("{\"%s\":%.17g,\"%s\":%.17g}", rot ? "Angle" : (hoist ? "Length" : "Position"),
                     d->axis_feedback.position, rot ? "Rate" : (hoist ? "Speed" : "Velocity"),
                     d->axis_feedback.velocity);
    } else if (m == CRANE_MSG_ROPE_ANGLE) {
        (void)printf("{\"Valid\":%d,\"AngleX\":%.17g,\"AngleY\":%.17g}", d->rope_angle.valid ? 1 : 0,
                     d->rope_angle.angle_x_rad, d->rope_angle.angle_y_rad);
    } else if ((m >= CRANE_MSG_TROLLEY_STATUS) && (m <= CRANE_MSG_HOIST_STATUS)) {
        (void)printf("{\"StatusWord\":%u,\"ModeDisplay\":%d,\"ErrorCode\":%u}", d->drive_status.status_word,
                     d->drive_status.mode_display, d->drive_status.error_code);
    } else if (m == CRANE_MSG_SYNC) {
        (void)printf("{\"SyncCounter\":%u}", d->sync_counter);
    } else if ((m >= CRANE_MSG_HEARTBEAT_CTRL) && (m <= CRANE_MSG_HEARTBEAT_ROPE_SENS)) {
        (void)printf("{\"NmtState\":%u}", d->nmt_state);
    } else {
        (void)printf("{\"ErrorCode\":%u,\"ErrorRegister\":%u,\"CraneFault\":%u,\"Detail\":%" PRIu32 "}",
                     d->emcy.error_code, d->emcy.error_register, d->emcy.crane_fault, d->emcy.detail);
    }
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
    if (argc < 3) {
        return usage();
    }
    crane_msg_t msg = CRANE_MSG_COUNT;
    if (find_msg(argv[2], &msg) != 0) {
        (void)fprintf(stderr, "unknown message %s\n", argv[2]);
        return 2;
    }
    long count = 1;
    for (int i = 3; i < (argc - 1); i++) {
        if (strcmp(argv[i], "--count") == 0) {
            count = strtol(argv[i + 1], NULL, 0);
        }
    }
    crane_tx_t tx;
    (void)crane_tx_init(&tx);
    for (long k = 0; k < count; k++) {
        crane_can_frame_t f;
        const int32_t rc = encode(&tx, msg, argc, argv, 3, &f);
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
        if ((rest == NULL) || (*rest != '#')) {
            return usage();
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
                return usage();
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
        return usage();
    }
    long count = -1;
    long timeout_ms = 5000;
    crane_can_filter_t filters[CRANE_CAN_PORT_MAX_FILTERS];
    uint32_t n_filters = 0U;
    for (int i = 3; i < (argc - 1); i++) {
        if (strcmp(argv[i], "--count") == 0) {
            count = strtol(argv[i + 1], NULL, 0);
        } else if (strcmp(argv[i], "--timeout-ms") == 0) {
            timeout_ms = strtol(argv[i + 1], NULL, 0);
        } else if ((strcmp(argv[i], "--filter") == 0) && (n_filters < CRANE_CAN_PORT_MAX_FILTERS)) {
            filters[n_filters].id = (uint32_t)strtoul(argv[i + 1], NULL, 0);
            filters[n_filters].mask = 0x7FFU;
            n_filters++;
        } else {
            /* value of a preceding option */
        }
    }
    crane_can_port_t port;
    int32_t rc = crane_can_port_open(&port, argv[2], filters, n_filters);
    if (rc != CRANE_CAN_OK) {
        (void)fprintf(stderr, "open %s: %s (errno %d)\n", argv[2], crane_can_strerror(rc), port.last_errno);
        return 1;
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
        rc = usage();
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
        rc = usage();
    }
    return rc;
}
