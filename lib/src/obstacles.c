/*
 * Obstacles in the x-z plane and the clearance of a payload path (craneopt/obstacles.h).
 */
#include <math.h>
#include <stdbool.h>
#include <stddef.h>

#include "craneopt/obstacles.h"
#include "internal.h"

#define FAR_AWAY CRANE_R(1e30) /* clearance without obstacles */

/* Diagnostic field names: string literals, one per polygon and check (status.h). */
#define FIELD_COUNT 0
#define FIELD_VERTEX 1
#define FIELD_CLOSED 2
#define FIELD_EDGE 3
#define FIELD_SELF 4
#define FIELD_AREA 5
#define FIELD_START 6
#define FIELD_END 7
#define FIELD_KINDS 8
static const char *const FIELDS[CRANE_OBSTACLES_MAX][FIELD_KINDS] = {
    {"obstacle[0].count", "obstacle[0].vertex", "obstacle[0].closed", "obstacle[0].edge", "obstacle[0].self_intersecting",
     "obstacle[0].area", "obstacle[0].covers_start", "obstacle[0].covers_end"},
    {"obstacle[1].count", "obstacle[1].vertex", "obstacle[1].closed", "obstacle[1].edge", "obstacle[1].self_intersecting",
     "obstacle[1].area", "obstacle[1].covers_start", "obstacle[1].covers_end"},
    {"obstacle[2].count", "obstacle[2].vertex", "obstacle[2].closed", "obstacle[2].edge", "obstacle[2].self_intersecting",
     "obstacle[2].area", "obstacle[2].covers_start", "obstacle[2].covers_end"},
    {"obstacle[3].count", "obstacle[3].vertex", "obstacle[3].closed", "obstacle[3].edge", "obstacle[3].self_intersecting",
     "obstacle[3].area", "obstacle[3].covers_start", "obstacle[3].covers_end"}};

static crane_real_t cross3(crane_real_t ax, crane_real_t az, crane_real_t bx, crane_real_t bz, crane_real_t cx,
                           crane_real_t cz)
{
    return ((bx - ax) * (cz - az)) - ((bz - az) * (cx - ax));
}

/* c on the segment a-b, given that a, b, c are collinear */
static bool on_segment(crane_real_t ax, crane_real_t az, crane_real_t bx, crane_real_t bz, crane_real_t cx, crane_real_t cz)
{
    return (cx >= CRANE_FMIN(ax, bx)) && (cx <= CRANE_FMAX(ax, bx)) && (cz >= CRANE_FMIN(az, bz)) &&
           (cz <= CRANE_FMAX(az, bz));
}

static crane_real_t sign_of(crane_real_t v)
{
    return (v > CRANE_R(0.0)) ? CRANE_R(1.0) : ((v < CRANE_R(0.0)) ? -CRANE_R(1.0) : CRANE_R(0.0));
}

/* Edges i and j of p cross or touch (closed segments). */
static bool edges_meet(const crane_polygon_t *p, int32_t i, int32_t j)
{
    const crane_real_t ax = p->x[i];
    const crane_real_t az = p->z[i];
    const crane_real_t bx = p->x[i + 1];
    const crane_real_t bz = p->z[i + 1];
    const crane_real_t cx = p->x[j];
    const crane_real_t cz = p->z[j];
    const crane_real_t dx = p->x[j + 1];
    const crane_real_t dz = p->z[j + 1];
    const crane_real_t d1 = sign_of(cross3(cx, cz, dx, dz, ax, az));
    const crane_real_t d2 = sign_of(cross3(cx, cz, dx, dz, bx, bz));
    const crane_real_t d3 = sign_of(cross3(ax, az, bx, bz, cx, cz));
    const crane_real_t d4 = sign_of(cross3(ax, az, bx, bz, dx, dz));
    bool meet = ((d1 * d2) < CRANE_R(0.0)) && ((d3 * d4) < CRANE_R(0.0));
    meet = meet || ((d1 == CRANE_R(0.0)) && on_segment(cx, cz, dx, dz, ax, az));
    meet = meet || ((d2 == CRANE_R(0.0)) && on_segment(cx, cz, dx, dz, bx, bz));
    meet = meet || ((d3 == CRANE_R(0.0)) && on_segment(ax, az, bx, bz, cx, cz));
    meet = meet || ((d4 == CRANE_R(0.0)) && on_segment(ax, az, bx, bz, dx, dz));
    return meet;
}

/* Adjacent edges i -> i+1 -> i+2 (indices mod the ring) fold back onto each other. */
static bool edges_fold(const crane_polygon_t *p, int32_t i, int32_t k)
{
    const crane_real_t ax = p->x[i];
    const crane_real_t az = p->z[i];
    const crane_real_t bx = p->x[i + 1];
    const crane_real_t bz = p->z[i + 1];
    const crane_real_t cx = p->x[k + 1];
    const crane_real_t cz = p->z[k + 1];
    const crane_real_t dot = ((ax - bx) * (cx - bx)) + ((az - bz) * (cz - bz));
    return (cross3(ax, az, bx, bz, cx, cz) == CRANE_R(0.0)) && (dot > CRANE_R(0.0));
}

/* Signed distance of (x, z) to polygon p: negative inside (even-odd rule). */
static crane_real_t signed_distance(const crane_polygon_t *p, crane_real_t x, crane_real_t z)
{
    crane_real_t d2 = FAR_AWAY;
    bool inside = false;
    for (int32_t i = 0; i < (p->count - 1); i++) {
        const crane_real_t ax = p->x[i];
        const crane_real_t az = p->z[i];
        const crane_real_t ex = p->x[i + 1] - ax;
        const crane_real_t ez = p->z[i + 1] - az;
        const crane_real_t len2 = (ex * ex) + (ez * ez);
        const crane_real_t u = CRANE_FMIN(CRANE_R(1.0), CRANE_FMAX(CRANE_R(0.0), (((x - ax) * ex) + ((z - az) * ez)) / len2));
        const crane_real_t qx = x - (ax + (u * ex));
        const crane_real_t qz = z - (az + (u * ez));
        d2 = CRANE_FMIN(d2, (qx * qx) + (qz * qz));
        if ((az > z) != (p->z[i + 1] > z)) {
            const crane_real_t xc = ax + (((z - az) / ez) * ex);
            if (x < xc) {
                inside = !inside;
            }
        }
    }
    const crane_real_t d = CRANE_SQRT(d2);
    return inside ? -d : d;
}

crane_real_t crane_obstacles_clearance(const crane_obstacles_t *obstacles, crane_real_t x, crane_real_t z,
                                       int32_t *nearest)
{
    crane_real_t best = FAR_AWAY;
    int32_t which = -1;
    for (int32_t k = 0; (obstacles != NULL) && (k < obstacles->count) && (k < CRANE_OBSTACLES_MAX); k++) {
        const crane_real_t c = signed_distance(&obstacles->polygon[k], x, z) - obstacles->clearance;
        if (c < best) {
            best = c;
            which = k;
        }
    }
    if (nearest != NULL) {
        *nearest = which;
    }
    return best;
}

static crane_status_t validate_polygon(const crane_polygon_t *p, int32_t k, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if ((p->count < 4) || (p->count > CRANE_OBSTACLE_POINTS_MAX)) {
        st = crane_fail(CRANE_E_RANGE, diag, FIELDS[k][FIELD_COUNT], (crane_real_t)p->count, CRANE_R(4.0),
                        (crane_real_t)CRANE_OBSTACLE_POINTS_MAX);
    }
    for (int32_t i = 0; (i < p->count) && (st == CRANE_OK); i++) {
        st = crane_check_range(FIELDS[k][FIELD_VERTEX], p->x[i], -CRANE_OBSTACLE_COORD_MAX, CRANE_OBSTACLE_COORD_MAX, diag);
        if (st == CRANE_OK) {
            st = crane_check_range(FIELDS[k][FIELD_VERTEX], p->z[i], -CRANE_OBSTACLE_COORD_MAX, CRANE_OBSTACLE_COORD_MAX, diag);
        }
    }
    const int32_t last = p->count - 1;
    if (st == CRANE_OK) {
        const crane_real_t gap = CRANE_HYPOT(p->x[last] - p->x[0], p->z[last] - p->z[0]);
        if (gap != CRANE_R(0.0)) {
            st = crane_fail(CRANE_E_RANGE, diag, FIELDS[k][FIELD_CLOSED], gap, CRANE_R(0.0), CRANE_R(0.0));
        }
    }
    for (int32_t i = 0; (i < last) && (st == CRANE_OK); i++) {
        if ((p->x[i] == p->x[i + 1]) && (p->z[i] == p->z[i + 1])) {
            st = crane_fail(CRANE_E_RANGE, diag, FIELDS[k][FIELD_EDGE], (crane_real_t)i, CRANE_R(0.0), CRANE_R(0.0));
        }
    }
    /* edges i and j (i < j): non-adjacent ones may not meet at all, adjacent ones not fold back */
    for (int32_t i = 0; (i < last) && (st == CRANE_OK); i++) {
        for (int32_t j = i + 1; (j < last) && (st == CRANE_OK); j++) {
            const bool next = (j == (i + 1));
            const bool wrap = ((i == 0) && (j == (last - 1))); /* adjacent through vertex 0: checked below */
            bool bad = false;
            if (next) {
                bad = edges_fold(p, i, j);
            } else if (!wrap) {
                bad = edges_meet(p, i, j);
            } else {
                /* the wrap-around pair */
            }
            if (bad) {
                st = crane_fail(CRANE_E_RANGE, diag, FIELDS[k][FIELD_SELF], (crane_real_t)i, CRANE_R(0.0), CRANE_R(0.0));
            }
        }
    }
    if (st == CRANE_OK) {
        /* the wrap-around pair: the last edge into vertex 0, then edge 0 */
        const int32_t wrap_edge = last - 1;
        const crane_real_t ax = p->x[wrap_edge];
        const crane_real_t az = p->z[wrap_edge];
        const crane_real_t dot = ((ax - p->x[0]) * (p->x[1] - p->x[0])) + ((az - p->z[0]) * (p->z[1] - p->z[0]));
        if ((cross3(ax, az, p->x[0], p->z[0], p->x[1], p->z[1]) == CRANE_R(0.0)) && (dot > CRANE_R(0.0))) {
            st = crane_fail(CRANE_E_RANGE, diag, FIELDS[k][FIELD_SELF], (crane_real_t)wrap_edge, CRANE_R(0.0), CRANE_R(0.0));
        }
    }
    if (st == CRANE_OK) {
        crane_real_t area2 = CRANE_R(0.0);
        for (int32_t i = 0; i < last; i++) {
            area2 += (p->x[i] * p->z[i + 1]) - (p->x[i + 1] * p->z[i]);
        }
        if (area2 == CRANE_R(0.0)) {
            st = crane_fail(CRANE_E_RANGE, diag, FIELDS[k][FIELD_AREA], CRANE_R(0.0), CRANE_R(0.0), FAR_AWAY);
        }
    }
    return st;
}

crane_status_t crane_obstacles_validate(const crane_obstacles_t *obstacles, const crane_trajectory_request_t *request,
                                        crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if (obstacles == NULL) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else if ((obstacles->count < 0) || (obstacles->count > CRANE_OBSTACLES_MAX)) {
        st = crane_fail(CRANE_E_RANGE, diag, "obstacles.count", (crane_real_t)obstacles->count, CRANE_R(0.0),
                        (crane_real_t)CRANE_OBSTACLES_MAX);
    } else {
        st = crane_check_range("clearance", obstacles->clearance, CRANE_R(0.0), CRANE_CLEARANCE_MAX, diag);
    }
    for (int32_t k = 0; (st == CRANE_OK) && (k < obstacles->count); k++) {
        st = validate_polygon(&obstacles->polygon[k], k, diag);
    }
    for (int32_t k = 0; (st == CRANE_OK) && (request != NULL) && (k < obstacles->count); k++) {
        const crane_polygon_t *p = &obstacles->polygon[k];
        const crane_real_t c0 = signed_distance(p, request->x0, request->z0) - obstacles->clearance;
        const crane_real_t c1 = signed_distance(p, request->x0 + request->xk, request->z0 + request->zk) - obstacles->clearance;
        if (!(c0 > CRANE_R(0.0))) {
            st = crane_fail(CRANE_E_RANGE, diag, FIELDS[k][FIELD_START], c0, CRANE_R(0.0), FAR_AWAY);
        } else if (!(c1 > CRANE_R(0.0))) {
            st = crane_fail(CRANE_E_RANGE, diag, FIELDS[k][FIELD_END], c1, CRANE_R(0.0), FAR_AWAY);
        } else {
            /* both ends clear */
        }
    }
    return st;
}

crane_status_t crane_path_clearance(const crane_trajectory_t *trajectory, const crane_obstacles_t *obstacles,
                                    int32_t intervals, crane_clearance_t *clearance, crane_real_t *bound,
                                    crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if ((trajectory == NULL) || (obstacles == NULL) || (clearance == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else if ((intervals < 16) || (intervals > 1000000)) {
        st = crane_fail(CRANE_E_RANGE, diag, "intervals", (crane_real_t)intervals, CRANE_R(16.0), CRANE_R(1000000.0));
    } else {
        const crane_real_t tc = trajectory->request.tc;
        const crane_real_t dt = tc / (crane_real_t)intervals;
        crane_real_t vmax = CRANE_R(0.0);
        crane_real_t amax = CRANE_R(0.0);
        clearance->value = FAR_AWAY;
        clearance->time = CRANE_R(0.0);
        clearance->x = trajectory->request.x0;
        clearance->z = trajectory->request.z0;
        clearance->obstacle = -1;
        for (int32_t k = 0; (k <= intervals) && (st == CRANE_OK) && (obstacles->count > 0); k++) {
            const crane_real_t t = tc * ((crane_real_t)k / (crane_real_t)intervals);
            crane_payload_state_t s;
            st = crane_trajectory_eval(trajectory, t, CRANE_SIDE_RIGHT, &s, diag);
            if (st == CRANE_OK) {
                int32_t which = -1;
                const crane_real_t c = crane_obstacles_clearance(obstacles, s.x[0], s.z[0], &which);
                if (c < clearance->value) {
                    clearance->value = c;
                    clearance->time = t;
                    clearance->x = s.x[0];
                    clearance->z = s.z[0];
                    clearance->obstacle = which;
                }
                vmax = CRANE_FMAX(vmax, CRANE_HYPOT(s.x[1], s.z[1]));
                amax = CRANE_FMAX(amax, CRANE_HYPOT(s.x[2], s.z[2]));
            }
        }
        if ((st == CRANE_OK) && (bound != NULL)) {
            /* |v| between ticks <= vmax + amax dt/2 (to second order); the nearer tick is <= dt/2 away */
            *bound = clearance->value - ((vmax + (amax * dt * CRANE_R(0.5))) * dt * CRANE_R(0.5));
        }
    }
    return st;
}
