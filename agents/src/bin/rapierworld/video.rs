//! `eval --video`: an episode as a GIF, or as an MP4 through ffmpeg, the rule `python -m rapierworld.video` follows
//! too: the suffix picks the format, MP4 needs an ffmpeg (here `IMAGEIO_FFMPEG_EXE`, imageio-ffmpeg's own setting,
//! or `ffmpeg` on PATH), and whatever would refuse the file is found before the episode is rendered.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use rapierworld_env::Image;

/// Frames per second of playback: one frame every 2nd env step of 1/80 s, so real time.
const FPS: u32 = 40;

/// The environment variable imageio-ffmpeg reads for the ffmpeg binary to use; honoured here as well.
const FFMPEG_ENV: &str = "IMAGEIO_FFMPEG_EXE";

enum Format {
    Gif,
    Mp4 { ffmpeg: PathBuf },
}

/// A video file about to be written: its format, checked, and a part file beside it (`name.part.gif` for
/// `name.gif`) that already exists, so that an unwritable place fails before rendering, and becomes the file when
/// every frame is in.
pub struct VideoFile {
    path: PathBuf,
    part: PathBuf,
    format: Format,
}

impl VideoFile {
    /// Checks `path` before anything is rendered: its suffix (.gif or .mp4), an ffmpeg for MP4, and that its
    /// directory takes a file.
    pub fn create(path: &Path) -> Result<Self, String> {
        let suffix = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let format = match suffix.as_deref() {
            Some("gif") => Format::Gif,
            Some("mp4") => Format::Mp4 { ffmpeg: find_ffmpeg().ok_or_else(no_ffmpeg)? },
            _ => return Err(format!("--video {}: the file must end in .gif or .mp4", path.display())),
        };
        let part = path.with_extension(format!("part.{}", suffix.as_deref().unwrap_or_default()));
        std::fs::File::create(&part).map_err(|e| format!("--video {}: cannot write there: {e}", path.display()))?;
        Ok(VideoFile { path: path.to_path_buf(), part, format })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes the `n` x `n` frames and returns how many the file holds (a GIF stores a run of identical frames as
    /// one longer frame; an MP4 holds every frame). On failure the part file is removed.
    pub fn write(self, n: usize, frames: &[Image]) -> Result<usize, String> {
        let written = match &self.format {
            Format::Gif => write_gif(&self.part, n, frames).map_err(|e| e.to_string()),
            Format::Mp4 { ffmpeg } => write_mp4(ffmpeg, &self.part, n, frames).map(|()| frames.len()),
        }
        .and_then(|written| std::fs::rename(&self.part, &self.path).map(|()| written).map_err(|e| e.to_string()));
        if written.is_err() {
            let _ = std::fs::remove_file(&self.part);
        }
        written.map_err(|e| format!("--video {}: {e}", self.path.display()))
    }
}

/// `IMAGEIO_FFMPEG_EXE` where set, else the first `ffmpeg` on PATH.
fn find_ffmpeg() -> Option<PathBuf> {
    if let Some(exe) = std::env::var_os(FFMPEG_ENV).filter(|v| !v.is_empty()) {
        return Some(PathBuf::from(exe));
    }
    std::env::split_paths(&std::env::var_os("PATH")?).map(|d| d.join("ffmpeg")).find(|p| p.is_file())
}

fn no_ffmpeg() -> String {
    format!(
        "--video: MP4 needs ffmpeg, and none was found ({FFMPEG_ENV} is not set and no ffmpeg is on PATH): install \
         ffmpeg, or `pip install imageio-ffmpeg` and set {FFMPEG_ENV}=\"$(python -c 'import imageio_ffmpeg; \
         print(imageio_ffmpeg.get_ffmpeg_exe())')\"; or write a .gif"
    )
}

/// Writes the frames as an endless GIF at about real time (3/100 s per rendered frame, every 2nd env step: GIF
/// counts delays in 1/100 s) and returns how many frames the file holds: a run of identical frames (the hand at rest after
/// success) is written once with the run's whole duration, as GIF readers would merge them anyway.
fn write_gif(path: &Path, n: usize, frames: &[Image]) -> std::io::Result<usize> {
    let file = std::fs::File::create(path)?;
    let mut enc = gif::Encoder::new(file, n as u16, n as u16, &[]).map_err(std::io::Error::other)?;
    enc.set_repeat(gif::Repeat::Infinite).map_err(std::io::Error::other)?;
    let mut written = 0;
    for run in frames.chunk_by(|a, b| a.rgb == b.rgb) {
        let mut frame = gif::Frame::from_rgb_speed(n as u16, n as u16, &run[0].rgb, 10);
        frame.delay = (3 * run.len()).min(u16::MAX as usize) as u16; // 1/100 s units
        enc.write_frame(&frame).map_err(std::io::Error::other)?;
        written += 1;
    }
    Ok(written)
}

/// Pipes the frames as raw RGB to ffmpeg, which encodes H.264 in yuv420p (what every player reads; the size padded
/// to even numbers, which yuv420p needs) into an MP4 at `path`.
fn write_mp4(ffmpeg: &Path, path: &Path, n: usize, frames: &[Image]) -> Result<(), String> {
    let size = format!("{n}x{n}");
    let fps = FPS.to_string();
    let mut child = Command::new(ffmpeg)
        .args(["-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", &size, "-r", &fps, "-i", "-"])
        .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-f", "mp4"])
        .arg(path)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run {}: {e}", ffmpeg.display()))?;
    let mut stdin = child.stdin.take().expect("piped");
    let fed = frames.iter().try_for_each(|f| stdin.write_all(&f.rgb));
    drop(stdin); // end of input: ffmpeg finishes the file
    let out = child.wait_with_output().map_err(|e| format!("{}: {e}", ffmpeg.display()))?;
    if !out.status.success() {
        return Err(format!("{} failed ({}): {}", ffmpeg.display(), out.status, String::from_utf8_lossy(&out.stderr).trim()));
    }
    fed.map_err(|e| format!("writing frames to {}: {e}", ffmpeg.display()))
}
