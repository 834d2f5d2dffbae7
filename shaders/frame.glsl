// frame.glsl: the frame state's uniforms (the page's URL and the CLI's options hold the same
// fields), read by the seeded hashes, the camera, the bloom and the wind.
// provides: u_seed u_time u_camZ u_gaze u_near u_far
// uses: nothing

uniform int u_seed;     // "New cavern": positions and shapes
uniform float u_time;   // wind and petal oscillation only (SPEC §2: never the bloom state)
uniform float u_camZ;   // camera travel coordinate (SPEC §9)
uniform vec2 u_gaze;    // drag offset of the look-ahead target along s and u, metres
uniform float u_near;   // d_near, "Near bloom"
uniform float u_far;    // d_far, "Far bud limit"
