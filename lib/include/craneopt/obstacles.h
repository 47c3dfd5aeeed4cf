/*
 * craneopt/obstacles.h - obstacles in the x-z plane (a hatch coaming, the hopper's rim) that the
 * payload must clear by a margin, its sway included.
 *
 * Each obstacle is a simple polygon in the crane frame (x towards the hopper, z up, origin O of
 * crane.ini), given as a closed ring: the first vertex repeated at the end. The payload position
 * (x, z) of crane_payload_state_t is the rope end, so it carries the sway; the clearance of a tick
 * is min over polygons of (signed distance of (x, z) to the polygon - clearance margin), negative
 * inside. Fixed capacity, owned by the caller: no heap, no state.
 */
#ifndef CRANEOPT_OBSTACLES_H
#define CRANEOPT_OBSTACLES_H

#include <stdint.h>

#include "craneopt/status.h"
#include "craneopt/trajectory.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CRANE_OBSTACLES_MAX 4        /**< polygons */
/* cppcheck-suppress misra-c2012-2.5 ; for the library's users: the capacity in distinct vertices */
#define CRANE_OBSTACLE_VERTICES_MAX 8 /**< distinct vertices of one polygon */
#define CRANE_OBSTACLE_POINTS_MAX 9 /**< the ring: CRANE_OBSTACLE_VERTICES_MAX vertices + the first again */
#define CRANE_OBSTACLE_COORD_MAX CRANE_R(10000.0) /**< [m] |x|, |z| of a vertex */
#define CRANE_CLEARANCE_MAX CRANE_R(10.0)         /**< [m] largest clearance margin */

/** One polygon as a closed ring: points[count - 1] == points[0], 4 <= count <= CRANE_OBSTACLE_POINTS_MAX. */
typedef struct {
    int32_t count;
    crane_real_t x[CRANE_OBSTACLE_POINTS_MAX];
    crane_real_t z[CRANE_OBSTACLE_POINTS_MAX];
} crane_polygon_t;

typedef struct {
    int32_t count;          /**< polygons in use, 0 .. CRANE_OBSTACLES_MAX (0 = no obstacle) */
    crane_real_t clearance; /**< [m] margin the payload keeps from every polygon, 0 .. CRANE_CLEARANCE_MAX */
    crane_polygon_t polygon[CRANE_OBSTACLES_MAX];
} crane_obstacles_t;

/** The smallest clearance of a path and where it occurs. */
typedef struct {
    crane_real_t value; /**< [m] min over the ticks of (distance - margin); +1e30 without obstacles */
    crane_real_t time;  /**< [s] the tick */
    crane_real_t x;     /**< [m] payload position there */
    crane_real_t z;
    int32_t obstacle;   /**< index of the nearest polygon (-1 without obstacles) */
} crane_clearance_t;

/**
 * Validates the obstacles for a transfer: count in range; each polygon's count in
 * [4, CRANE_OBSTACLE_POINTS_MAX], vertices finite within CRANE_OBSTACLE_COORD_MAX, the ring closed,
 * no zero-length edge, no two edges crossing or touching (not self-intersecting), non-zero area; and
 * neither the start (x0, z0) nor the end (x0 + xk, z0 + zk) of request within a polygon or closer to
 * it than the margin. request may be NULL (then the end points are not checked).
 * Errors: CRANE_E_NULL; CRANE_E_NOT_FINITE / CRANE_E_RANGE with diag naming the field, e.g.
 * "obstacle[1].closed" (value: the distance between the first and last point, range [0, 0]),
 * "obstacle[0].self_intersecting" (value: the first edge of the crossing pair),
 * "obstacle[2].covers_start" / ".covers_end" (value: the clearance, range [0, 1e30]).
 */
crane_status_t crane_obstacles_validate(const crane_obstacles_t *obstacles, const crane_trajectory_request_t *request,
                                        crane_diag_t *diag);

/**
 * Clearance of one point: min over polygons of (signed distance - margin) [m]; +1e30 without
 * obstacles. *nearest (optional) receives the polygon's index (-1 without). The obstacles must be valid.
 */
crane_real_t crane_obstacles_clearance(const crane_obstacles_t *obstacles, crane_real_t x, crane_real_t z,
                                       int32_t *nearest);

/**
 * The clearance of a planned path on `intervals` steps of [0, tc] (plus the rest points before and
 * after), the payload with its sway. Between two ticks the payload moves at most v_max dt, so the
 * continuous path's clearance is at least value - v_max dt / 2; *bound (optional) receives that
 * guaranteed lower bound. Errors: CRANE_E_NULL, CRANE_E_RANGE ("intervals"), the evaluation's.
 */
crane_status_t crane_path_clearance(const crane_trajectory_t *trajectory, const crane_obstacles_t *obstacles,
                                    int32_t intervals, crane_clearance_t *clearance, crane_real_t *bound,
                                    crane_diag_t *diag);

#ifdef __cplusplus
}
#endif

#endif /* CRANEOPT_OBSTACLES_H */
