// output.glsl: the output encoding: linear radiance to display values (exposure, ACES tone
// map, gamma 2.2), and the one output dither before the 8-bit display target.
// provides: EXPOSURE encodeDisplay ditheredOutput
// uses: common.glsl (acesToneMap)

const float EXPOSURE = 1.35;

// Display value of linear radiance (not yet dithered or clamped).
vec3 encodeDisplay(vec3 radiance) {
    vec3 color = acesToneMap(radiance * EXPOSURE);
    return pow(color, vec3(1.0 / 2.2));
}

// The display target's pixel: a display colour dithered by +-half an 8-bit step (dither in
// [0, 1), the pixel's interleaved gradient noise), clamped.
vec4 ditheredOutput(vec3 color, float dither) {
    color += (dither - 0.5) / 255.0;
    return vec4(clamp(color, 0.0, 1.0), 1.0);
}
