// Present: the display pass's image (sRGB-encoded Rgba8Unorm) into a render
// target of another 8-bit format (a canvas's Bgra8Unorm): texel for texel at
// the same size, the nearest texel when the image is smaller (a preview).
// One triangle covers the target; each fragment loads the texel under it.

@group(0) @binding(0) var image: texture_2d<f32>;

struct Out {
    @builtin(position) position: vec4<f32>,
    // 0..1 across the target, top-left origin (as the image's rows).
    @location(0) uv: vec2<f32>,
}

@vertex
fn vs(@builtin(vertex_index) i: u32) -> Out {
    // (-1,-1), (3,-1), (-1,3): the whole target.
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    return Out(vec4<f32>(x, y, 0.0, 1.0), vec2<f32>(0.5 * (x + 1.0), 0.5 * (1.0 - y)));
}

@fragment
fn fs(in: Out) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(image));
    // At a pixel centre uv · size = texel + 0.5 for a same-sized image.
    let texel = clamp(vec2<i32>(floor(in.uv * vec2<f32>(size))), vec2<i32>(0), size - vec2<i32>(1));
    return textureLoad(image, texel, 0);
}
