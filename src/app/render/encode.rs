//! Frames to files: an animated GIF (always available), numbered PNG frames in a
//! directory, or an MP4 through `ffmpeg` when it is on the PATH. Every output is written
//! through a temporary and a rename (PNG frames as one published set with a manifest), so
//! a killed run leaves no partial file under the final name. An existing file is replaced
//! only if it is a contact-rrt video ([`MARK`]) or owned by the set of its directory, or
//! with `--force` ([`crate::app::publish::place`]).
use crate::app::publish::{self, Claim};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// The mark in every video `render` writes (a GIF comment, MP4 `comment` metadata): an
/// existing file that carries it may be replaced.
pub const MARK: &str = "written by contact-rrt render";

/// The command's claim on what it writes. `render` refuses an `--out` that is one of its
/// inputs (the scene, the plan set) before it renders (`render::cli`), so no input is
/// named here.
fn claim(force: bool) -> Claim<'static> {
    Claim {
        command: "render",
        force,
        inputs: &[],
    }
}

/// Whether `path` is a video `render` wrote (it carries [`MARK`] in its first MiB).
pub fn is_ours(path: &Path) -> bool {
    use std::io::Read;
    let mut head = Vec::new();
    let read = std::fs::File::open(path).and_then(|f| f.take(1 << 20).read_to_end(&mut head));
    read.is_ok() && head.windows(MARK.len()).any(|w| w == MARK.as_bytes())
}

/// The directory and file name of a video path.
fn split(p: &Path) -> io::Result<(PathBuf, String)> {
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = p.file_name().and_then(|n| n.to_str()).ok_or_else(|| {
        io::Error::new(io::ErrorKind::InvalidInput, "the output needs a file name")
    })?;
    Ok((dir, name.to_string()))
}

/// Checks, before any frame is rendered, that `out` may be written (see [`open`]).
pub fn check(out: &Output, force: bool) -> io::Result<()> {
    match out {
        Output::Frames(d) => {
            if d.symlink_metadata().is_ok_and(|m| m.is_file()) {
                return Err(io::Error::new(
                    io::ErrorKind::AlreadyExists,
                    format!(
                        "{} is a file, not a directory for PNG frames; name a directory, a .gif or a .mp4",
                        d.display()
                    ),
                ));
            }
            publish::check(d, &claim(force), &[])
        }
        Output::Gif(p) | Output::Mp4(p) => {
            let (dir, name) = split(p)?;
            publish::check_place(&dir, &name, &claim(force), &is_ours)
        }
    }
}

/// Where the frames go, chosen by the `--out` name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Output {
    /// An animated GIF (`*.gif`).
    Gif(PathBuf),
    /// An H.264 MP4 through ffmpeg (`*.mp4`).
    Mp4(PathBuf),
    /// `frame_00000.png`, ... in a directory (any other name).
    Frames(PathBuf),
}

impl Output {
    /// The output a path names: by its extension, else a directory of PNG frames.
    pub fn from_path(p: &Path) -> Output {
        match p
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
        {
            Some(e) if e == "gif" => Output::Gif(p.to_path_buf()),
            Some(e) if e == "mp4" => Output::Mp4(p.to_path_buf()),
            _ => Output::Frames(p.to_path_buf()),
        }
    }

    /// The file or directory written.
    pub fn path(&self) -> &Path {
        match self {
            Output::Gif(p) | Output::Mp4(p) | Output::Frames(p) => p,
        }
    }
}

/// Receives frames (RGB, top-down) in order.
pub trait FrameSink: Send {
    /// One frame.
    fn push(&mut self, rgb: &[u8]) -> io::Result<()>;
    /// Writes the output; `hold_last_s` keeps the last frame on screen a while (GIF).
    fn finish(self: Box<Self>) -> io::Result<()>;
}

/// Opens the sink for `out`; checks what can be checked before any frame is rendered
/// (ffmpeg on the PATH, the parent directory, an existing file, [`check`]). `force`:
/// replace what is not a contact-rrt output there.
pub fn open(
    out: &Output,
    width: usize,
    height: usize,
    fps: f64,
    force: bool,
) -> io::Result<Box<dyn FrameSink>> {
    check(out, force)?;
    let parent = |p: &Path| -> PathBuf {
        match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        }
    };
    match out {
        Output::Gif(p) => {
            let dir = parent(p);
            if !dir.is_dir() {
                return Err(io::Error::new(
                    io::ErrorKind::NotFound,
                    format!("directory {} does not exist", dir.display()),
                ));
            }
            Ok(Box::new(GifSink::new(
                p.clone(),
                width,
                height,
                fps,
                force,
            )?))
        }
        Output::Frames(d) => Ok(Box::new(PngSink {
            dir: d.clone(),
            width,
            height,
            files: Vec::new(),
            force,
        })),
        Output::Mp4(p) => {
            let sink = Mp4Sink::spawn(p, &parent(p), (width, height), fps, force)?;
            Ok(Box::new(sink))
        }
    }
}

/// GIF: one global palette (NeuQuant over the first frame), each frame mapped through a
/// 15-bit colour lookup table and encoded as it comes; delays in centiseconds that add up
/// to the true timing; the last frame is held 1.5 s before the loop starts again.
struct GifSink {
    path: PathBuf,
    width: usize,
    height: usize,
    fps: f64,
    /// Encoder and lookup table, from the first frame on.
    enc: Option<(gif::Encoder<Vec<u8>>, Vec<u8>)>,
    /// The latest frame's indices, written when its successor (or the end) comes.
    pending: Option<Vec<u8>>,
    written: usize,
    force: bool,
}

impl GifSink {
    fn new(
        path: PathBuf,
        width: usize,
        height: usize,
        fps: f64,
        force: bool,
    ) -> io::Result<GifSink> {
        if width > u16::MAX as usize || height > u16::MAX as usize {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "a GIF is at most 65535 pixels wide and high",
            ));
        }
        Ok(GifSink {
            path,
            width,
            height,
            fps,
            enc: None,
            pending: None,
            written: 0,
            force,
        })
    }

    /// Writes the pending frame with its delay (plus `extra_cs`).
    fn flush(&mut self, extra_cs: u64) -> io::Result<()> {
        let (Some(idx), Some((enc, _))) = (self.pending.take(), self.enc.as_mut()) else {
            return Ok(());
        };
        let cs = |k: usize| (k as f64 * 100.0 / self.fps).round() as u64;
        let k = self.written;
        let delay = (cs(k + 1) - cs(k)).max(2) + extra_cs;
        let frame = gif::Frame {
            width: self.width as u16,
            height: self.height as u16,
            delay: delay.min(u16::MAX as u64) as u16,
            buffer: std::borrow::Cow::Owned(idx),
            ..gif::Frame::default()
        };
        enc.write_frame(&frame).map_err(io::Error::other)?;
        self.written += 1;
        Ok(())
    }
}

/// Colours every palette holds besides the first frame's: the overlays (the tip trace
/// first appears later), white labels, black.
fn fixed_colours() -> Vec<[u8; 3]> {
    use super::overlay::*;
    let c = |rgba: [f32; 4]| rgba.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
    let mut v: Vec<[u8; 3]> = [TRACE_RGBA, PATH_RGBA, TIP_RGBA, GOAL_RGBA, PSEUDO_GOAL_RGBA]
        .iter()
        .map(|&x| {
            let [r, g, b, _] = c(x);
            [r, g, b]
        })
        .collect();
    v.extend([[255, 255, 255], [0, 0, 0]]);
    v
}

/// The palette (256 RGB entries: NeuQuant over a frame plus [`fixed_colours`]), and a
/// table from 15-bit RGB to its nearest entry.
fn palette_of(rgb: &[u8]) -> (Vec<u8>, Vec<u8>) {
    let rgba: Vec<u8> = rgb
        .chunks_exact(3)
        .flat_map(|p| [p[0], p[1], p[2], 255])
        .collect();
    let fixed = fixed_colours();
    let nq = color_quant::NeuQuant::new(10, 256 - fixed.len(), &rgba);
    let mut palette = nq.color_map_rgb();
    palette.extend(fixed.iter().flatten());
    let mut lut = vec![0u8; 1 << 15];
    for (k, slot) in lut.iter_mut().enumerate() {
        let c = [(k >> 10) & 31, (k >> 5) & 31, k & 31].map(|v| ((v << 3) | (v >> 2)) as i32);
        let best = palette
            .chunks_exact(3)
            .enumerate()
            .min_by_key(|(_, p)| (0..3).map(|i| (p[i] as i32 - c[i]).pow(2)).sum::<i32>())
            .map(|(i, _)| i)
            .unwrap_or(0);
        *slot = best as u8;
    }
    (palette, lut)
}

impl FrameSink for GifSink {
    fn push(&mut self, rgb: &[u8]) -> io::Result<()> {
        if self.enc.is_none() {
            let (palette, lut) = palette_of(rgb);
            let mut enc =
                gif::Encoder::new(Vec::new(), self.width as u16, self.height as u16, &palette)
                    .map_err(io::Error::other)?;
            enc.set_repeat(gif::Repeat::Infinite)
                .map_err(io::Error::other)?;
            enc.write_raw_extension(gif::Extension::Comment.into(), &[MARK.as_bytes()])
                .map_err(io::Error::other)?;
            self.enc = Some((enc, lut));
        }
        self.flush(0)?;
        let lut = &self.enc.as_ref().expect("made above").1;
        self.pending = Some(
            rgb.chunks_exact(3)
                .map(|p| {
                    let k = ((p[0] as usize >> 3) << 10)
                        | ((p[1] as usize >> 3) << 5)
                        | (p[2] as usize >> 3);
                    lut[k]
                })
                .collect(),
        );
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> io::Result<()> {
        self.flush(150)?;
        let Some((enc, _)) = self.enc.take() else {
            return Err(io::Error::other("no frame was rendered"));
        };
        let bytes = enc.into_inner().map_err(io::Error::other)?;
        let (dir, name) = split(&self.path)?;
        publish::place(&dir, &name, &claim(self.force), &is_ours, &mut |p| {
            let (d, n) = split(p)?;
            publish::write_atomic(&d, &n, &bytes)
        })
    }
}

/// PNG frames, published into the directory as one set (with `manifest.json`).
struct PngSink {
    dir: PathBuf,
    width: usize,
    height: usize,
    files: Vec<(String, Vec<u8>)>,
    force: bool,
}

/// One RGB frame as PNG bytes.
pub fn png_bytes(rgb: &[u8], width: usize, height: usize) -> io::Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut e = png::Encoder::new(&mut out, width as u32, height as u32);
        e.set_color(png::ColorType::Rgb);
        e.set_depth(png::BitDepth::Eight);
        e.set_compression(png::Compression::Fast);
        let mut w = e.write_header().map_err(io::Error::other)?;
        w.write_image_data(rgb).map_err(io::Error::other)?;
    }
    Ok(out)
}

impl FrameSink for PngSink {
    fn push(&mut self, rgb: &[u8]) -> io::Result<()> {
        let name = format!("frame_{:05}.png", self.files.len());
        self.files
            .push((name, png_bytes(rgb, self.width, self.height)?));
        Ok(())
    }

    fn finish(self: Box<Self>) -> io::Result<()> {
        let files: Vec<(&str, &[u8])> = self
            .files
            .iter()
            .map(|(n, b)| (n.as_str(), &b[..]))
            .collect();
        publish::publish(&self.dir, &claim(self.force), &files).map(|_| ())
    }
}

/// MP4 through ffmpeg (raw RGB on its stdin), into a temporary renamed at the end.
struct Mp4Sink {
    child: Child,
    tmp: PathBuf,
    path: PathBuf,
    force: bool,
}

impl Mp4Sink {
    fn spawn(
        path: &Path,
        dir: &Path,
        (width, height): (usize, usize),
        fps: f64,
        force: bool,
    ) -> io::Result<Mp4Sink> {
        let tmp = dir.join(crate::app::publish::temp_name("video") + ".mp4");
        let child = Command::new("ffmpeg")
            .args(["-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24"])
            .args(["-s", &format!("{width}x{height}"), "-r", &format!("{fps}")])
            .args(["-i", "-", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
            .args(["-c:v", "libx264", "-pix_fmt", "yuv420p", "-movflags", "+faststart"])
            .args(["-metadata", &format!("comment={MARK}"), "-f", "mp4"])
            .arg(&tmp)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| {
                if e.kind() == io::ErrorKind::NotFound {
                    io::Error::new(
                        io::ErrorKind::NotFound,
                        "ffmpeg is not on the PATH, and MP4 needs it: install it (apt-get install ffmpeg) or write a .gif",
                    )
                } else {
                    e
                }
            })?;
        Ok(Mp4Sink {
            child,
            tmp,
            path: path.to_path_buf(),
            force,
        })
    }
}

impl FrameSink for Mp4Sink {
    fn push(&mut self, rgb: &[u8]) -> io::Result<()> {
        self.child
            .stdin
            .as_mut()
            .ok_or_else(|| io::Error::other("ffmpeg's stdin is closed"))?
            .write_all(rgb)
    }

    fn finish(mut self: Box<Self>) -> io::Result<()> {
        drop(self.child.stdin.take());
        let out = self.child.wait_with_output()?;
        let result = if out.status.success() {
            let tmp = self.tmp.clone();
            split(&self.path).and_then(|(dir, name)| {
                publish::place(&dir, &name, &claim(self.force), &is_ours, &mut |p| {
                    std::fs::rename(&tmp, p)
                })
            })
        } else {
            let msg = String::from_utf8_lossy(&out.stderr);
            Err(io::Error::other(format!(
                "ffmpeg failed ({}): {}",
                out.status,
                msg.lines().next().unwrap_or("no message")
            )))
        };
        if result.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        result
    }
}
