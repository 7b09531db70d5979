//! `undersea video`: the animated scene rendered offline, frame by frame,
//! encoded with ffmpeg (or written as PNGs with `--frames-dir`). The output
//! file appears only when complete: frames go to a hidden folder beside it and
//! the encoded video is renamed into place at the end.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::Context;
use clap::Args;
use undersea_render::renderer::RenderSession;
use undersea_render::GpuContext;

use crate::cli::CliError;
use crate::render_cmd::{gpu_error, write_png_displayed, SceneArgs};
use undersea_world::tonemap::Display;

#[derive(Debug, Args)]
pub struct VideoArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Length of the video [s] (greater than 0 to 3600); starts at render.time_s.
    #[arg(long, default_value_t = 10.0, allow_hyphen_values = true)]
    pub seconds: f64,
    /// Frames per second (1 to 240).
    #[arg(long, default_value_t = 30)]
    pub fps: u32,
    /// Encoded video (needs ffmpeg on PATH), e.g. demo.mp4.
    #[arg(long, value_name = "FILE.mp4")]
    pub out: Option<PathBuf>,
    /// Write the frames as PNGs into this folder instead (frame_00000.png, …).
    #[arg(long, value_name = "DIR")]
    pub frames_dir: Option<PathBuf>,
}

/// Whether an `ffmpeg` that runs is on PATH.
pub fn ffmpeg_available() -> bool {
    Command::new("ffmpeg").arg("-version").output().map(|o| o.status.success()).unwrap_or(false)
}

fn render_frames(args: &VideoArgs, dir: &Path, frames: u32) -> Result<(), CliError> {
    let scene = args.scene.load()?;
    let ctx = pollster::block_on(GpuContext::new_headless()).map_err(gpu_error)?;
    // One session: the passes and tables are built once, and the temporal
    // history carries from frame to frame (clamped where the waves moved).
    let mut session = RenderSession::new(ctx, &scene).map_err(gpu_error)?;
    let bar = indicatif::ProgressBar::new(frames as u64);
    bar.set_style(indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {elapsed} elapsed, ETA {eta}").unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()));
    // With auto exposure the exposure adapts from frame to frame (render.exposure_adaptation_s).
    let mut exposure_ev = None;
    for i in 0..frames {
        let mut s = scene.clone();
        s.render.time_s = scene.render.time_s + i as f64 / args.fps as f64;
        // A camera path in the scene file moves the camera with the wave time.
        s.camera = scene.camera.at(s.render.time_s);
        session.set_scene(&s).map_err(gpu_error)?;
        let img = session.render().map_err(gpu_error)?;
        let display = Display::for_frame(&s.render, &img.xyz, exposure_ev, 1.0 / args.fps as f64);
        exposure_ev = Some(display.exposure_ev);
        write_png_displayed(&dir.join(format!("frame_{i:05}.png")), &img, &display)?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(())
}

pub fn run(args: &VideoArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if !(args.seconds.is_finite() && args.seconds > 0.0 && args.seconds <= 3600.0) {
        return Err(CliError::Usage(format!("--seconds: {} is outside the allowed range greater than 0 to 3600 s", args.seconds)));
    }
    if !(1..=240).contains(&args.fps) {
        return Err(CliError::Usage(format!("--fps: {} is outside the allowed range 1 to 240", args.fps)));
    }
    let frames = (args.seconds * args.fps as f64).ceil().max(1.0) as u32;
    if let Some(p) = &args.out {
        crate::output::check_file_target("--out", p)?;
    }
    if let Some(d) = &args.frames_dir {
        crate::output::check_dir_target("--frames-dir", d)?;
    }
    match (&args.out, &args.frames_dir) {
        (None, None) | (Some(_), Some(_)) => Err(CliError::Usage("give exactly one of --out FILE.mp4 or --frames-dir DIR".into())),
        (None, Some(dir)) => {
            std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
            render_frames(args, dir, frames)?;
            writeln!(out, "{frames} frames written to {}", dir.display()).context("write")?;
            Ok(())
        }
        (Some(path), None) => {
            if !ffmpeg_available() {
                return Err(CliError::Usage("--out: ffmpeg was not found on PATH (install it, e.g. apt-get install ffmpeg, or use --frames-dir DIR)".into()));
            }
            let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
            let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_else(|| "video".into());
            let tmp_dir = parent.join(format!(".{name}.frames-{}", std::process::id()));
            let tmp_video = parent.join(format!(".{name}.tmp-{}.mp4", std::process::id()));
            std::fs::create_dir_all(&tmp_dir).with_context(|| format!("cannot create {}", tmp_dir.display()))?;
            let result = (|| -> Result<(), CliError> {
                render_frames(args, &tmp_dir, frames)?;
                let status = Command::new("ffmpeg")
                    .args(["-loglevel", "error", "-y", "-framerate", &args.fps.to_string(), "-i"])
                    .arg(tmp_dir.join("frame_%05d.png"))
                    .args(["-c:v", "libx264", "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
                    .arg(&tmp_video)
                    .status()
                    .context("run ffmpeg")?;
                if !status.success() {
                    return Err(CliError::Runtime(anyhow::anyhow!("ffmpeg failed ({status})")));
                }
                std::fs::rename(&tmp_video, path).with_context(|| format!("cannot move the video to {}", path.display()))?;
                Ok(())
            })();
            let _ = std::fs::remove_dir_all(&tmp_dir);
            let _ = std::fs::remove_file(&tmp_video);
            result?;
            writeln!(out, "{frames} frames encoded to {}", path.display()).context("write")?;
            Ok(())
        }
    }
}
