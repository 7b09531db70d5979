// Present: the display pass's image (sRGB-encoded Rgba8Unorm) into a render
// target of another 8-bit format (a canvas's Bgra8Unorm), texel for texel.
// One triangle covers the target; each fragment loads the texel under it.

@group(0) @binding(0) var image: texture_2d<f32>;

@vertex
fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    // (-1,-1), (3,-1), (-1,3): the whole target.
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

@fragment
fn fs(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(image));
    let texel = min(vec2<i32>(p.xy), size - vec2<i32>(1));
    return textureLoad(image, texel, 0);
}
