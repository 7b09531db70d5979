// The fine cascade's height gradient (∂h/∂x, ∂h/∂z) as a mip chain, so that
// the mesh's fragments read it filtered over their footprint (the hardware's
// trilinear look-up): a gradient averaged over an area is the exact box
// filter of the surface there, so waves shorter than a pixel shade as their
// mean slope instead of aliasing into sparkle.

@group(0) @binding(0) var src: texture_2d<f32>;
@group(0) @binding(1) var dst: texture_storage_2d<rgba16float, write>;

// Level 0: the FFT pass's slopes texture (∂h/∂x, ∂h/∂z, …).
@compute @workgroup_size(8, 8, 1)
fn first(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = textureDimensions(dst);
    if (gid.x >= n.x || gid.y >= n.y) {
        return;
    }
    let s = textureLoad(src, vec2<i32>(gid.xy), 0);
    textureStore(dst, vec2<i32>(gid.xy), vec4<f32>(s.x, s.y, 0.0, 0.0));
}

// Level k from level k − 1: the mean of its 2×2 texels.
@compute @workgroup_size(8, 8, 1)
fn down(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = textureDimensions(dst);
    if (gid.x >= n.x || gid.y >= n.y) {
        return;
    }
    let p = vec2<i32>(gid.xy) * 2;
    let s = textureLoad(src, p, 0) + textureLoad(src, p + vec2<i32>(1, 0), 0) + textureLoad(src, p + vec2<i32>(0, 1), 0) + textureLoad(src, p + vec2<i32>(1, 1), 0);
    textureStore(dst, vec2<i32>(gid.xy), 0.25 * s);
}
