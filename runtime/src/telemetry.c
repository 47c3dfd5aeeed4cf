/*
 * LCM telemetry and events (craneruntime/telemetry.h).
 */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h> /* cppcheck-suppress misra-c2012-21.6 ; snprintf of the event text, outside the scan program */
#include <string.h>

#include <lcm/lcm.h>

#include "craneruntime_command_t.h"
#include "craneruntime_event_t.h"
#include "craneruntime_telemetry_t.h"
#include "craneruntime/telemetry.h"

/* One encode buffer for every message: lcm-gen's *_publish() mallocs one per message, which would
 * put the heap in the scan cycle (found by the soak's valgrind allocation count, tests/soak). The
 * scan cycle is single-threaded, so one static buffer serves telemetry and events. */
#define TELEMETRY_BUF_BYTES 2048
static uint8_t g_buf[TELEMETRY_BUF_BYTES];

/* n: the message's encoded size (hash included), encoded: what the encoder wrote. */
static bool publish_encoded(crane_telemetry_t *tel, const char *channel, int n, int encoded)
{
    return (tel->lcm != NULL) && (n > 0) && (n <= TELEMETRY_BUF_BYTES) && (encoded == n) &&
           (lcm_publish((lcm_t *)tel->lcm, channel, g_buf, (unsigned int)n) == 0);
}

static void on_command(const lcm_recv_buf_t *rbuf, const char *channel, const craneruntime_command_t *msg,
                       void *user)
{
    crane_telemetry_t *tel = (crane_telemetry_t *)user; /* cppcheck-suppress misra-c2012-11.5 ; LCM's subscription API passes the user pointer as void * */
    (void)rbuf;
    (void)channel;
    if ((msg->kind >= (int8_t)CRANE_CMD_START) && (msg->kind <= (int8_t)CRANE_CMD_STOP)) {
        tel->cmd.kind = (crane_cmd_kind_t)msg->kind;
        tel->cmd.x0 = msg->x0;
        tel->cmd.z0 = msg->z0;
        tel->cmd.end_point = (msg->end_point >= 0) ? (uint32_t)msg->end_point : 99U;
        tel->has_cmd = true;
    }
}

crane_rt_status_t crane_telemetry_open(crane_telemetry_t *tel, const char *url, const char *telemetry_channel,
                                       const char *events_channel, const char *command_channel)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((tel == NULL) || (url == NULL) || (telemetry_channel == NULL) || (events_channel == NULL) ||
        (command_channel == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        (void)memset(tel, 0, sizeof(*tel));
        tel->telemetry_channel = telemetry_channel;
        tel->events_channel = events_channel;
        tel->command_channel = command_channel;
        /* NULL: liblcm uses $LCM_DEFAULT_URL, then its built-in default */
        tel->lcm = lcm_create((url[0] != '\0') ? url : NULL);
        if (tel->lcm == NULL) {
            st = CRANE_RT_E_IO;
        } else {
            /* the subscription is allocated here, at initialisation, and freed in close */
            tel->cmd_sub = craneruntime_command_t_subscribe((lcm_t *)tel->lcm, command_channel, &on_command, tel);
        }
    }
    return st;
}

void crane_telemetry_publish(crane_telemetry_t *tel, const crane_telemetry_sample_t *s)
{
    if ((tel != NULL) && (s != NULL) && (s->outputs != NULL) && (s->inputs != NULL)) {
        craneruntime_telemetry_t m;
        const crane_program_outputs_t *o = s->outputs;
        uint32_t a;
        (void)memset(&m, 0, sizeof(m));
        m.seq = tel->seq;
        m.cycle = (int64_t)s->cycle;
        m.t = s->t;
        m.wall_ns = s->wall_ns;
        m.phase = (int8_t)o->phase;
        m.cause = (int8_t)s->cause;
        m.t_phase = o->t_phase;
        m.ref_x = o->ref_x;
        m.ref_z = o->ref_z;
        m.ref_psi = o->ref_psi;
        m.meas_x = o->meas_x;
        m.meas_z = o->meas_z;
        for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            m.axis_valid[a] = s->inputs->axis[a].valid ? 1 : 0;
            m.axis_pos[a] = s->inputs->axis[a].position;
            m.axis_vel[a] = s->inputs->axis[a].velocity;
        }
        m.mode = (int8_t)o->mode;
        m.enable = o->enable ? 1 : 0;
        m.brake_release = o->brake_release ? 1 : 0;
        m.trolley_force = o->effort[CRANE_AXIS_TROLLEY]; /* the LCM message keeps a field per drive */
        m.slew_torque = o->effort[CRANE_AXIS_SLEW];
        m.luff_torque = o->effort[CRANE_AXIS_LUFF];
        m.hoist_mode = (int8_t)o->hoist_mode;
        m.hoist_length = o->hoist_length;
        m.hoist_speed = o->hoist_speed;
        m.e2e_errors = (int64_t)s->e2e_errors;
        m.rx_rejected = (int64_t)s->rx_rejected;
        m.missing = (int64_t)s->missing;
        m.lockstep_timeouts = (int64_t)s->lockstep_timeouts;
        m.tx_errors = (int64_t)s->tx_errors;
        m.telemetry_failures = (int64_t)tel->failures;
        m.exec_us = s->exec_us;
        m.exec_min_us = s->exec_min_us;
        m.exec_max_us = s->exec_max_us;
        m.exec_mean_us = s->exec_mean_us;
        m.wake_latency_us = s->wake_latency_us;
        m.wake_max_us = s->wake_max_us;
        m.overruns = (int64_t)s->overruns;
        m.load_mass = o->load_mass;
        m.load_mass_valid = o->load_mass_valid ? 1 : 0;
        /* the sequence number advances per attempt: a failed publish shows as a gap and a count */
        tel->seq++;
        {
            const int n = craneruntime_telemetry_t_encoded_size(&m);
            const int encoded = ((n > 0) && (n <= TELEMETRY_BUF_BYTES))
                                    ? craneruntime_telemetry_t_encode(g_buf, 0, n, &m) : -1;
            if (!publish_encoded(tel, tel->telemetry_channel, n, encoded)) {
                tel->failures++;
            }
        }
    }
}

void crane_telemetry_event_text(const crane_program_event_t *ev, char *buf, size_t n)
{
    if ((ev != NULL) && (buf != NULL) && (n > 0U)) {
        const char *text = (ev->text != NULL) ? ev->text : "";
        if (ev->why.field != NULL) {
            (void)snprintf(buf, n, "%s: %s = %g, allowed [%g, %g]", text, ev->why.field, ev->why.value,
                           ev->why.min, ev->why.max);
        } else {
            (void)snprintf(buf, n, "%s", text);
        }
    }
}

void crane_telemetry_event(crane_telemetry_t *tel, uint64_t cycle, double t, const crane_program_event_t *ev,
                           crane_cause_t cause)
{
    if ((tel != NULL) && (ev != NULL)) {
        craneruntime_event_t m;
        char empty[1] = {'\0'};
        char text[256];
        m.seq = tel->event_seq;
        m.cycle = (int64_t)cycle;
        m.t = t;
        m.from_phase = (int8_t)ev->from;
        m.to_phase = (int8_t)ev->to;
        m.cause = (int8_t)cause;
        m.detail = ev->detail;
        m.rejected = ev->rejected ? 1 : 0;
        /* lcm-gen's string members are char *; the strings are static literals, never written */
        m.phase_name = (char *)crane_phase_name(ev->to);   /* cppcheck-suppress misra-c2012-11.8 ; lcm-gen declares string members char *: the static name is never written */
        m.cause_name = (char *)crane_cause_name(cause);    /* cppcheck-suppress misra-c2012-11.8 ; lcm-gen declares string members char *: the static name is never written */
        crane_telemetry_event_text(ev, text, sizeof(text));
        m.text = (text[0] != '\0') ? text : empty;
        tel->event_seq++;
        {
            const int n = craneruntime_event_t_encoded_size(&m);
            const int encoded = ((n > 0) && (n <= TELEMETRY_BUF_BYTES))
                                    ? craneruntime_event_t_encode(g_buf, 0, n, &m) : -1;
            if (!publish_encoded(tel, tel->events_channel, n, encoded)) {
                tel->failures++;
            }
        }
    }
}

bool crane_telemetry_poll_command(crane_telemetry_t *tel, crane_operator_cmd_t *cmd)
{
    bool got = false;
    if ((tel != NULL) && (cmd != NULL) && (tel->lcm != NULL)) {
        (void)lcm_handle_timeout((lcm_t *)tel->lcm, 0);
        if (tel->has_cmd) {
            *cmd = tel->cmd;
            tel->has_cmd = false;
            got = true;
        }
    }
    return got;
}

void crane_telemetry_close(crane_telemetry_t *tel)
{
    if ((tel != NULL) && (tel->lcm != NULL)) {
        if (tel->cmd_sub != NULL) {
            (void)craneruntime_command_t_unsubscribe((lcm_t *)tel->lcm,
                                                     (craneruntime_command_t_subscription_t *)tel->cmd_sub); /* cppcheck-suppress misra-c2012-11.5 ; the header keeps LCM's type out of the runtime's API */
            tel->cmd_sub = NULL;
        }
        lcm_destroy((lcm_t *)tel->lcm);
        tel->lcm = NULL;
    }
}
