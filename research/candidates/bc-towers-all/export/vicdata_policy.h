/* vicdata_policy.h: the onboard step of bc-towers-all (vicdata export-policy; see policy.json).
 *
 * One call per control tick at 100 Hz: raw signals in, the next state and the gains out
 * (k_l in N/m, k_a in N m/rad, after the safety layer the simulator applies). Inputs:
 *   [0..2] angular_velocity: rad/s, body rate in body axes
 *   [3..5] attitude_error: rad, rotation vector from the reference attitude to the body attitude
 *   [6..8] position_error: m, body position minus reference, wall frame
 *   [9..11] linear_velocity: m/s, body velocity in the wall frame
 *   [12..17] wrench: N, N m: F/T at the pole root in body axes, the force and moment the body exerts on the tool, bias removed
 *   [18..21] quaternion: w, x, y, z: body attitude in the wall frame (unit quaternion)
 */
#ifndef VICDATA_POLICY_H
#define VICDATA_POLICY_H

#define VICDATA_POLICY_N_INPUTS 22
#define VICDATA_POLICY_N_STATE 17

/* Write the initial state (the start of an episode). */
void vicdata_policy_reset(float *state);
/* One control tick: reads inputs[VICDATA_POLICY_N_INPUTS], updates state[VICDATA_POLICY_N_STATE]. */
void vicdata_policy_step(const float *inputs, float *state, float gains[2]);

#endif
