//! `undersea render` and `undersea scene`.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use undersea_render::renderer::{RenderOutput, Renderer};
use undersea_render::{GpuContext, GpuError};
use undersea_scene::{load_scene, Scene, SceneError};

use crate::cli::CliError;

#[derive(Debug, Args, Clone)]
pub struct SceneArgs {
    /// Scene file (TOML); without it the built-in default scene.
    #[arg(long, value_name = "FILE.toml")]
    pub scene: Option<PathBuf>,
    /// Override a scene field: KEY=VALUE with a TOML value (bare words are strings). Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    pub sets: Vec<String>,
    /// Image width [pixels] (overrides render.width).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height [pixels] (overrides render.height).
    #[arg(long)]
    pub height: Option<u32>,
    /// Time of the waves [s] (overrides render.time_s).
    #[arg(long, allow_hyphen_values = true)]
    pub time_s: Option<f64>,
}

impl SceneArgs {
    /// The scene: file or default, then --width/--height/--time-s, then each --set; validated.
    /// A camera with a path stands on it at `render.time_s` (as frame `render.time_s` of a video).
    pub fn load(&self) -> Result<Scene, CliError> {
        let mut sets = Vec::new();
        if let Some(w) = self.width {
            sets.push(format!("render.width={w}"));
        }
        if let Some(h) = self.height {
            sets.push(format!("render.height={h}"));
        }
        if let Some(t) = self.time_s {
            sets.push(format!("render.time_s={}", if t.is_finite() { format!("{t:?}") } else { "nan".into() }));
        }
        sets.extend(self.sets.iter().cloned());
        let mut scene = load_scene(self.scene.as_deref(), &sets).map_err(|e| match e {
            SceneError::Io { .. } | SceneError::Parse { .. } | SceneError::Invalid(_) | SceneError::Set(_) => CliError::Usage(e.to_string()),
        })?;
        scene.camera = scene.camera.at(scene.render.time_s);
        Ok(scene)
    }
}

#[derive(Debug, Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Output PNG (sRGB, exposure and tone mapping from the scene).
    #[arg(long, value_name = "FILE.png")]
    pub out: PathBuf,
    /// Also write the linear CIE XYZ image [H, W, 3] (W/(m²·sr); ×683 = cd/m²): float32 .npy, or OpenEXR for a .exr name.
    #[arg(long, value_name = "FILE.npy|FILE.exr")]
    pub xyz: Option<PathBuf>,
    /// Ground-truth channels to write beside the image: depth,range,normal,segmentation,transmission,backscatter,clean.
    #[arg(long, value_name = "LIST")]
    pub aov: Option<String>,
    /// Folder for the channels (a file each) and camera.json (intrinsics, extrinsics, the scene).
    #[arg(long, value_name = "DIR")]
    pub aov_dir: Option<PathBuf>,
    /// File format of the channels: npy (float32 NumPy) or exr (32-bit float OpenEXR; Y, or R, G, B for 3-vectors). Default npy.
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub aov_format: Option<crate::aov::AovFormat>,
}

#[derive(Debug, Args)]
pub struct SceneCmdArgs {
    /// Print the default scene with every field commented.
    #[arg(long)]
    pub print_default: bool,
    #[command(flatten)]
    pub scene: SceneArgs,
}

pub fn gpu_error(e: GpuError) -> CliError {
    match e {
        GpuError::Unsupported { field, message } => CliError::Usage(format!("{field}: {message}")),
        GpuError::NoAdapter(_) | GpuError::NoDevice { .. } => CliError::Usage(e.to_string()),
        other => CliError::Runtime(anyhow::anyhow!("{other}")),
    }
}

/// Renders with a fresh headless context.
pub fn render_scene(scene: &Scene) -> Result<(RenderOutput, String), CliError> {
    let ctx = pollster::block_on(GpuContext::new_headless()).map_err(gpu_error)?;
    let name = ctx.describe();
    let out = Renderer::new(ctx).render(scene).map_err(gpu_error)?;
    Ok((out, name))
}

/// The PNG of `out` through the scene's display transform and exposure (metered when `render.auto_exposure`).
pub fn write_png(path: &std::path::Path, out: &RenderOutput, render: &undersea_scene::scene::Render) -> Result<(), CliError> {
    write_png_displayed(path, out, &undersea_world::tonemap::Display::for_image(render, &out.xyz))
}

/// The PNG of `out` through `display` (its transform at its exposure).
pub fn write_png_displayed(path: &std::path::Path, out: &RenderOutput, display: &undersea_world::tonemap::Display) -> Result<(), CliError> {
    let pixels = undersea_world::tonemap::xyz_to_srgb8(&out.xyz, display);
    let mut img = image::RgbImage::new(out.width, out.height);
    for (i, p) in pixels.iter().enumerate() {
        img.put_pixel(i as u32 % out.width, i as u32 / out.width, image::Rgb(*p));
    }
    crate::output::write_png(path, &img)?;
    Ok(())
}

pub fn run_render(args: &RenderArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if !args.out.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) {
        return Err(CliError::Usage(format!("--out: '{}' must end in .png", args.out.display())));
    }
    if let Some(p) = &args.xyz {
        crate::exr_io::check_xyz_name("--xyz", p)?;
    }
    if args.aov.is_some() != args.aov_dir.is_some() {
        return Err(CliError::Usage("--aov LIST and --aov-dir DIR go together (the channels and the folder they are written to)".into()));
    }
    if args.aov_format.is_some() && args.aov.is_none() {
        return Err(CliError::Usage("--aov-format needs --aov LIST and --aov-dir DIR (it is the format of those channels)".into()));
    }
    let made: Vec<&std::path::Path> = args.aov_dir.iter().map(|d| d.as_path()).collect();
    crate::output::check_file_target_in("--out", &args.out, &made)?;
    if let Some(p) = &args.xyz {
        crate::output::check_file_target_in("--xyz", p, &made)?;
    }
    if let Some(d) = &args.aov_dir {
        crate::output::check_dir_target("--aov-dir", d)?;
    }
    let aovs = args.aov.as_deref().map(crate::aov::Aov::parse_list).transpose()?;
    let scene = args.scene.load()?;
    let t0 = std::time::Instant::now();
    let (img, adapter) = match (&aovs, &args.aov_dir) {
        (Some(aovs), Some(dir)) => {
            let ctx = pollster::block_on(GpuContext::new_headless()).map_err(gpu_error)?;
            let name = ctx.describe();
            (crate::aov::render_with(ctx, &scene, dir, aovs, args.aov_format.unwrap_or_default())?, name)
        }
        _ => render_scene(&scene)?,
    };
    write_png(&args.out, &img, &scene.render)?;
    if let Some(path) = &args.xyz {
        crate::exr_io::write_xyz(path, img.width, img.height, &img.xyz)?;
    }
    let passes: Vec<String> = img.pass_ms.iter().map(|(n, ms)| format!("{n} {ms:.1} ms")).collect();
    writeln!(out, "rendered {}x{} on {adapter} in {:.1} s ({}) -> {}", img.width, img.height, t0.elapsed().as_secs_f64(), passes.join(", "), args.out.display()).context("write")?;
    Ok(())
}

pub fn run_scene(args: &SceneCmdArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if args.print_default {
        write!(out, "{}", undersea_scene::doc::commented_default()).context("write")?;
        return Ok(());
    }
    // Without --print-default: validate and print the effective scene.
    let scene = args.scene.load()?;
    write!(out, "{}", scene.to_toml()).context("write")?;
    Ok(())
}
