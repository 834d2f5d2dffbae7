// noise.glsl: value noise for the rock and the floor (C2 between lattice values).
// provides: valueNoise3 valueNoise2 fbm2
// uses: common.glsl (smootherstep01, hash3i, hash4i), salts.glsl (SALT_ROCK_NOISE, SALT_FLOOR_NOISE)

// Value noise for the rock: C2 (the quintic fade between lattice values), in [0, 1].
float valueNoise3(vec3 p) {
    vec3 cell = floor(p);
    vec3 f = p - cell;
    vec3 w = vec3(smootherstep01(f.x), smootherstep01(f.y), smootherstep01(f.z));
    ivec3 c = ivec3(cell);
    float n000 = hash4i(c,                SALT_ROCK_NOISE);
    float n100 = hash4i(c + ivec3(1, 0, 0), SALT_ROCK_NOISE);
    float n010 = hash4i(c + ivec3(0, 1, 0), SALT_ROCK_NOISE);
    float n110 = hash4i(c + ivec3(1, 1, 0), SALT_ROCK_NOISE);
    float n001 = hash4i(c + ivec3(0, 0, 1), SALT_ROCK_NOISE);
    float n101 = hash4i(c + ivec3(1, 0, 1), SALT_ROCK_NOISE);
    float n011 = hash4i(c + ivec3(0, 1, 1), SALT_ROCK_NOISE);
    float n111 = hash4i(c + ivec3(1, 1, 1), SALT_ROCK_NOISE);
    float x00 = mix(n000, n100, w.x);
    float x10 = mix(n010, n110, w.x);
    float x01 = mix(n001, n101, w.x);
    float x11 = mix(n011, n111, w.x);
    return mix(mix(x00, x10, w.y), mix(x01, x11, w.y), w.z);
}

float valueNoise2(vec2 p) {
    vec2 cell = floor(p);
    vec2 f = p - cell;
    vec2 w = vec2(smootherstep01(f.x), smootherstep01(f.y));
    ivec2 c = ivec2(cell);
    float n00 = hash3i(c.x,     c.y,     SALT_FLOOR_NOISE);
    float n10 = hash3i(c.x + 1, c.y,     SALT_FLOOR_NOISE);
    float n01 = hash3i(c.x,     c.y + 1, SALT_FLOOR_NOISE);
    float n11 = hash3i(c.x + 1, c.y + 1, SALT_FLOOR_NOISE);
    return mix(mix(n00, n10, w.x), mix(n01, n11, w.x), w.y);
}

// Two-octave noise in [0, 1]; the weights sum to 1 so the bound is exact.
float fbm2(vec2 p) {
    return 0.65 * valueNoise2(p) + 0.35 * valueNoise2(p * 2.03 + vec2(17.1, 9.2));
}
