//! WGSL composition: `#include "lib/NAME.wgsl"` (and a pass's parts,
//! `#include "water/NAME.wgsl"`) lines are replaced by the library file (each
//! included once), so shared code has one definition;
//! `#include "gen/types.wgsl"` is the structs and constants generated from
//! their Rust definitions (`gpu_types.rs`).

/// The shared WGSL library, embedded at compile time.
const LIBRARY: &[(&str, &str)] = &[
    ("lib/colour.wgsl", include_str!("shaders/lib/colour.wgsl")),
    ("lib/complex.wgsl", include_str!("shaders/lib/complex.wgsl")),
    ("lib/optics.wgsl", include_str!("shaders/lib/optics.wgsl")),
    ("lib/terrain.wgsl", include_str!("shaders/lib/terrain.wgsl")),
    ("lib/ocean.wgsl", include_str!("shaders/lib/ocean.wgsl")),
    ("lib/caustics.wgsl", include_str!("shaders/lib/caustics.wgsl")),
    ("lib/photon.wgsl", include_str!("shaders/lib/photon.wgsl")),
    ("lib/housing.wgsl", include_str!("shaders/lib/housing.wgsl")),
    ("lib/lights.wgsl", include_str!("shaders/lib/lights.wgsl")),
    ("lib/light_field.wgsl", include_str!("shaders/lib/light_field.wgsl")),
    ("lib/objects.wgsl", include_str!("shaders/lib/objects.wgsl")),
    // The water pass in parts (its bindings first; water.wgsl and probe.wgsl include them).
    ("water/bindings.wgsl", include_str!("passes/water/bindings.wgsl")),
    ("water/tables.wgsl", include_str!("passes/water/tables.wgsl")),
    ("water/sky.wgsl", include_str!("passes/water/sky.wgsl")),
    ("water/surface.wgsl", include_str!("passes/water/surface.wgsl")),
];

/// The generated prelude of shared structs and constants ([`crate::gpu_types::prelude`]).
pub const GENERATED_TYPES: &str = "gen/types.wgsl";

/// Expands the includes of `source`. Unknown includes are an error naming the file.
pub fn compose(source: &str) -> Result<String, String> {
    let mut done: Vec<&str> = Vec::new();
    expand(source, &mut done, 0)
}

fn expand(source: &str, done: &mut Vec<&'static str>, depth: usize) -> Result<String, String> {
    if depth > 8 {
        return Err("#include nesting deeper than 8".into());
    }
    let mut out = String::with_capacity(source.len());
    for line in source.lines() {
        let t = line.trim();
        if let Some(rest) = t.strip_prefix("#include") {
            let name = rest.trim().trim_matches('"');
            let (key, body) = if name == GENERATED_TYPES {
                (GENERATED_TYPES, crate::gpu_types::prelude())
            } else {
                LIBRARY.iter().find(|(k, _)| *k == name).copied().ok_or_else(|| format!("unknown WGSL include '{name}'"))?
            };
            if !done.contains(&key) {
                done.push(key);
                out.push_str(&expand(body, done, depth + 1)?);
            }
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    Ok(out)
}

/// [`compose`] for a pass's shader file `label`, as a GPU error naming the file.
pub fn compose_for(source: &str, label: &str) -> Result<String, crate::GpuError> {
    compose(source).map_err(|message| crate::GpuError::Validation { context: label.into(), message })
}

/// The shader module of composed WGSL `source` (call inside
/// [`crate::GpuContext::checked`], which turns WGSL errors into `GpuError::Validation`).
pub fn create_module(device: &wgpu::Device, label: &str, source: String) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some(label), source: wgpu::ShaderSource::Wgsl(source.into()) })
}

#[cfg(test)]
mod tests {
    #[test]
    fn includes_expand_once_and_unknown_ones_fail() {
        let s = super::compose("#include \"lib/complex.wgsl\"\n#include \"lib/complex.wgsl\"\nfn f() {}").unwrap();
        assert_eq!(s.matches("fn cmul(").count(), 1);
        assert!(super::compose("#include \"lib/nope.wgsl\"").is_err());
    }
}
