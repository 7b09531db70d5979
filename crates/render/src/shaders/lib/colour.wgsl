// The sRGB transfer function and its inverse (IEC 61966-2-1), per channel of
// linear values in [0, 1] (CPU twins: undersea_optics::colour::srgb_encode,
// srgb_decode): the display's encoding and the objects' textures.

fn srgb_decode3(c: vec3<f32>) -> vec3<f32> {
    return select(pow((c + 0.055) / 1.055, vec3<f32>(2.4)), c / 12.92, c <= vec3<f32>(0.04045));
}

fn srgb_encode3(c: vec3<f32>) -> vec3<f32> {
    return select(1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055, 12.92 * c, c <= vec3<f32>(0.0031308));
}
