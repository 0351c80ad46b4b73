//! A V4L2 capture device (a RealSense's colour stream through uvcvideo, a webcam),
//! streamed through memory-mapped buffers, each frame turned to grey.
//!
//! Written on libc's `ioctl` and `mmap` against the kernel's stable ABI (the structs
//! below mirror `linux/videodev2.h` on 64-bit Linux; their sizes are tested), instead of
//! the `v4l` crate, whose bindgen build needs libclang. Accepts YUYV (the luma is taken
//! as is), GREY, and MJPG (decoded).

use super::{Frame, FrameError, FrameSource};
use crate::gray::GrayImage;
use std::ffi::CString;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum DeviceError {
    #[error("{}: {why}", .device.display())]
    Open { device: PathBuf, why: String },
    #[error("{}: not a video capture device ({why})", .device.display())]
    NotCapture { device: PathBuf, why: String },
    #[error("{}: {call} failed: {source}", .device.display())]
    Call { device: PathBuf, call: &'static str, source: std::io::Error },
    #[error("{}: the driver offers {got_width}×{got_height} {got_format}, not the {width}×{height} of the camera file, in YUYV, GREY or MJPG", .device.display())]
    Format { device: PathBuf, width: u32, height: u32, got_width: u32, got_height: u32, got_format: String },
    #[error("{}: no frame within {seconds} s", .device.display())]
    Timeout { device: PathBuf, seconds: f64 },
}

const fn fourcc(code: &[u8; 4]) -> u32 {
    code[0] as u32 | (code[1] as u32) << 8 | (code[2] as u32) << 16 | (code[3] as u32) << 24
}

pub const YUYV: u32 = fourcc(b"YUYV");
pub const GREY: u32 = fourcc(b"GREY");
pub const MJPG: u32 = fourcc(b"MJPG");

const BUF_TYPE_VIDEO_CAPTURE: u32 = 1;
const MEMORY_MMAP: u32 = 1;
const FIELD_NONE: u32 = 1;
const CAP_VIDEO_CAPTURE: u32 = 0x1;
const CAP_STREAMING: u32 = 0x0400_0000;
const CAP_DEVICE_CAPS: u32 = 0x8000_0000;

#[repr(C)]
pub(crate) struct Capability {
    driver: [u8; 16],
    card: [u8; 32],
    bus_info: [u8; 32],
    version: u32,
    capabilities: u32,
    device_caps: u32,
    reserved: [u32; 3],
}

#[repr(C)]
#[derive(Clone, Copy)]
struct PixFormat {
    width: u32,
    height: u32,
    pixelformat: u32,
    field: u32,
    bytesperline: u32,
    sizeimage: u32,
    colorspace: u32,
    private: u32,
    flags: u32,
    ycbcr_enc: u32,
    quantization: u32,
    xfer_func: u32,
}

/// `struct v4l2_format`: the type, then a 200-byte union aligned to 8 (it holds pointers).
#[repr(C)]
pub(crate) struct Format {
    kind: u32,
    _pad: u32,
    pix: PixFormat,
    _rest: [u8; 200 - std::mem::size_of::<PixFormat>()],
}

#[repr(C)]
pub(crate) struct RequestBuffers {
    count: u32,
    kind: u32,
    memory: u32,
    capabilities: u32,
    flags: u8,
    reserved: [u8; 3],
}

#[repr(C)]
#[derive(Clone, Copy)]
pub(crate) struct Buffer {
    index: u32,
    kind: u32,
    bytesused: u32,
    flags: u32,
    field: u32,
    _pad: u32,
    timestamp: libc::timeval,
    timecode: [u32; 4],
    sequence: u32,
    memory: u32,
    /// The union `m`: for MMAP, the offset (its first 4 bytes).
    offset: u64,
    length: u32,
    reserved2: u32,
    request_fd: u32,
    _pad2: u32,
}

const fn ioc(dir: u64, nr: u64, size: usize) -> u64 {
    dir << 30 | (size as u64) << 16 | (b'V' as u64) << 8 | nr
}
const READ: u64 = 2;
const WRITE: u64 = 1;
pub(crate) const QUERYCAP: u64 = ioc(READ, 0, std::mem::size_of::<Capability>());
pub(crate) const S_FMT: u64 = ioc(READ | WRITE, 5, std::mem::size_of::<Format>());
pub(crate) const REQBUFS: u64 = ioc(READ | WRITE, 8, std::mem::size_of::<RequestBuffers>());
pub(crate) const QUERYBUF: u64 = ioc(READ | WRITE, 9, std::mem::size_of::<Buffer>());
pub(crate) const QBUF: u64 = ioc(READ | WRITE, 15, std::mem::size_of::<Buffer>());
pub(crate) const DQBUF: u64 = ioc(READ | WRITE, 17, std::mem::size_of::<Buffer>());
pub(crate) const STREAMON: u64 = ioc(WRITE, 18, std::mem::size_of::<i32>());
pub(crate) const STREAMOFF: u64 = ioc(WRITE, 19, std::mem::size_of::<i32>());

/// Buffers the driver fills in turn.
const BUFFERS: u32 = 4;

/// An open, streaming capture device.
pub struct Camera {
    device: PathBuf,
    fd: i32,
    maps: Vec<(*mut libc::c_void, usize)>,
    width: u32,
    height: u32,
    format: u32,
    bytes_per_line: u32,
    /// How long to wait for a frame (s).
    pub timeout: f64,
}

// SAFETY: the descriptor and mappings are owned by this value alone.
unsafe impl Send for Camera {}

fn zeroed<T>() -> T {
    // SAFETY: only used for the plain-old-data structs above, for which all-zero is valid.
    unsafe { std::mem::zeroed() }
}

impl Camera {
    /// Opens `device`, asks for `width` × `height` (YUYV, else GREY, else MJPG) and
    /// starts streaming.
    pub fn open(device: &Path, width: u32, height: u32) -> Result<Camera, DeviceError> {
        let open_error = |why: String| DeviceError::Open { device: device.into(), why };
        let path =
            CString::new(device.as_os_str().as_encoded_bytes()).map_err(|_| open_error("a NUL in the path".into()))?;
        // SAFETY: a valid C string; the descriptor is owned by the Camera (closed in Drop).
        let fd = unsafe { libc::open(path.as_ptr(), libc::O_RDWR | libc::O_NONBLOCK | libc::O_CLOEXEC) };
        if fd < 0 {
            return Err(open_error(std::io::Error::last_os_error().to_string()));
        }
        let mut camera = Camera {
            device: device.into(),
            fd,
            maps: Vec::new(),
            width,
            height,
            format: 0,
            bytes_per_line: 0,
            timeout: 2.0,
        };
        let mut cap: Capability = zeroed();
        if let Err(e) = camera.ioctl(QUERYCAP, &mut cap, "VIDIOC_QUERYCAP") {
            let why = match &e {
                DeviceError::Call { source, .. } => source.to_string(),
                other => other.to_string(),
            };
            return Err(DeviceError::NotCapture { device: device.into(), why });
        }
        let caps = if cap.capabilities & CAP_DEVICE_CAPS != 0 { cap.device_caps } else { cap.capabilities };
        if caps & CAP_VIDEO_CAPTURE == 0 || caps & CAP_STREAMING == 0 {
            return Err(DeviceError::NotCapture {
                device: device.into(),
                why: format!("capabilities {caps:#x} lack video capture or streaming"),
            });
        }
        camera.set_format(width, height)?;
        camera.start()?;
        Ok(camera)
    }

    fn ioctl<T>(&self, request: u64, arg: &mut T, call: &'static str) -> Result<(), DeviceError> {
        loop {
            // SAFETY: `arg` is the struct this request's number encodes the size of.
            let r = unsafe { libc::ioctl(self.fd, request as _, arg as *mut T) };
            if r >= 0 {
                return Ok(());
            }
            let e = std::io::Error::last_os_error();
            if e.kind() != std::io::ErrorKind::Interrupted {
                return Err(DeviceError::Call { device: self.device.clone(), call, source: e });
            }
        }
    }

    fn set_format(&mut self, width: u32, height: u32) -> Result<(), DeviceError> {
        let mut last = (0, 0, 0);
        for wanted in [YUYV, GREY, MJPG] {
            let mut f: Format = zeroed();
            f.kind = BUF_TYPE_VIDEO_CAPTURE;
            f.pix.width = width;
            f.pix.height = height;
            f.pix.pixelformat = wanted;
            f.pix.field = FIELD_NONE;
            self.ioctl(S_FMT, &mut f, "VIDIOC_S_FMT")?;
            if f.pix.width == width && f.pix.height == height && f.pix.pixelformat == wanted {
                self.format = wanted;
                self.bytes_per_line = f.pix.bytesperline.max(if wanted == YUYV { 2 * width } else { width });
                return Ok(());
            }
            last = (f.pix.width, f.pix.height, f.pix.pixelformat);
        }
        let got_format = String::from_utf8_lossy(&last.2.to_le_bytes()).into_owned();
        Err(DeviceError::Format {
            device: self.device.clone(),
            width,
            height,
            got_width: last.0,
            got_height: last.1,
            got_format,
        })
    }

    fn start(&mut self) -> Result<(), DeviceError> {
        let mut req = RequestBuffers { count: BUFFERS, kind: BUF_TYPE_VIDEO_CAPTURE, memory: MEMORY_MMAP, ..zeroed() };
        self.ioctl(REQBUFS, &mut req, "VIDIOC_REQBUFS")?;
        for index in 0..req.count {
            let mut buf = Buffer { index, kind: BUF_TYPE_VIDEO_CAPTURE, memory: MEMORY_MMAP, ..zeroed() };
            self.ioctl(QUERYBUF, &mut buf, "VIDIOC_QUERYBUF")?;
            // SAFETY: maps the driver's buffer at the offset it gave; unmapped in Drop.
            let map = unsafe {
                libc::mmap(
                    std::ptr::null_mut(),
                    buf.length as usize,
                    libc::PROT_READ | libc::PROT_WRITE,
                    libc::MAP_SHARED,
                    self.fd,
                    (buf.offset & 0xffff_ffff) as libc::off_t,
                )
            };
            if map == libc::MAP_FAILED {
                return Err(DeviceError::Call {
                    device: self.device.clone(),
                    call: "mmap",
                    source: std::io::Error::last_os_error(),
                });
            }
            self.maps.push((map, buf.length as usize));
            self.ioctl(QBUF, &mut buf, "VIDIOC_QBUF")?;
        }
        let mut kind = BUF_TYPE_VIDEO_CAPTURE as i32;
        self.ioctl(STREAMON, &mut kind, "VIDIOC_STREAMON")
    }

    /// Waits for the next frame (up to `timeout`) and returns it in grey.
    pub fn capture(&mut self) -> Result<Frame, FrameError> {
        let mut poll = libc::pollfd { fd: self.fd, events: libc::POLLIN, revents: 0 };
        // SAFETY: one valid pollfd.
        let ready = unsafe { libc::poll(&mut poll, 1, (self.timeout * 1000.0) as i32) };
        if ready == 0 {
            return Err(DeviceError::Timeout { device: self.device.clone(), seconds: self.timeout }.into());
        }
        let mut buf = Buffer { kind: BUF_TYPE_VIDEO_CAPTURE, memory: MEMORY_MMAP, ..zeroed() };
        self.ioctl(DQBUF, &mut buf, "VIDIOC_DQBUF")?;
        let converted = self.convert(&buf);
        // The buffer goes back to the driver whatever the conversion made of it.
        self.ioctl(QBUF, &mut buf, "VIDIOC_QBUF")?;
        let image = converted?;
        Ok(Frame {
            image,
            name: format!("{} #{}", self.device.display(), buf.sequence),
            captured: captured_at(&buf.timestamp),
        })
    }

    fn convert(&self, buf: &Buffer) -> Result<GrayImage, FrameError> {
        let (map, length) = self.maps.get(buf.index as usize).copied().ok_or_else(|| DeviceError::Call {
            device: self.device.clone(),
            call: "VIDIOC_DQBUF",
            source: std::io::Error::other(format!("buffer index {} was never mapped", buf.index)),
        })?;
        // SAFETY: the mapping is `length` bytes; the driver filled `bytesused` of them.
        let data = unsafe { std::slice::from_raw_parts(map as *const u8, (buf.bytesused as usize).min(length)) };
        let layout = Layout {
            format: self.format,
            width: self.width as usize,
            height: self.height as usize,
            stride: self.bytes_per_line as usize,
        };
        gray_of(data, layout, &self.device)
    }
}

/// How a captured buffer is laid out.
#[derive(Clone, Copy, Debug)]
struct Layout {
    format: u32,
    width: usize,
    height: usize,
    /// Bytes from one row to the next (YUYV, GREY).
    stride: usize,
}

/// A captured buffer in grey: YUYV's luma bytes, GREY as it is, MJPG decoded; a buffer too
/// short or a JPEG of another size is an error naming the device.
fn gray_of(data: &[u8], layout: Layout, device: &Path) -> Result<GrayImage, FrameError> {
    let Layout { format, width: w, height: h, stride } = layout;
    let bad = |why: String| DeviceError::Call {
        device: device.into(),
        call: "VIDIOC_DQBUF",
        source: std::io::Error::other(why),
    };
    if format == MJPG {
        let image = GrayImage::decode(data, device)?;
        if (image.width(), image.height()) != (w, h) {
            return Err(bad(format!("an MJPG frame of {}×{}, {w}×{h} asked", image.width(), image.height())).into());
        }
        return Ok(image);
    }
    let step = if format == YUYV { 2 } else { 1 };
    let needed = stride * h.saturating_sub(1) + step * w;
    if w == 0 || h == 0 || stride < step * w || data.len() < needed {
        return Err(bad(format!("a frame of {} bytes, {needed} expected", data.len())).into());
    }
    let mut pixels = Vec::with_capacity(w * h);
    for row in 0..h {
        pixels.extend(data[row * stride..].iter().step_by(step).take(w));
    }
    Ok(GrayImage::new(w, h, pixels).expect("w × h pixels"))
}

/// The instant of a buffer's timestamp: uvcvideo stamps frames on CLOCK_MONOTONIC, the
/// clock `Instant` reads, as the age of the frame now. A timestamp in the future or
/// unset (0) is taken as now.
fn captured_at(stamp: &libc::timeval) -> std::time::Instant {
    let now = std::time::Instant::now();
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: a valid timespec to write to.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut t) };
    let now_ns = t.tv_sec as i128 * 1_000_000_000 + t.tv_nsec as i128;
    let stamp_ns = stamp.tv_sec as i128 * 1_000_000_000 + stamp.tv_usec as i128 * 1000;
    let age = now_ns - stamp_ns;
    if stamp_ns == 0 || !(0..10_000_000_000).contains(&age) {
        return now;
    }
    now.checked_sub(std::time::Duration::from_nanos(age as u64)).unwrap_or(now)
}

impl FrameSource for Camera {
    fn next_frame(&mut self) -> Option<Result<Frame, FrameError>> {
        Some(self.capture())
    }
}

impl Drop for Camera {
    fn drop(&mut self) {
        let mut kind = BUF_TYPE_VIDEO_CAPTURE as i32;
        let _ = self.ioctl(STREAMOFF, &mut kind, "VIDIOC_STREAMOFF");
        for (map, length) in self.maps.drain(..) {
            // SAFETY: each mapping was made in `start`, unmapped once.
            unsafe { libc::munmap(map, length) };
        }
        // SAFETY: the descriptor was opened in `open` and is closed once.
        unsafe { libc::close(self.fd) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The kernel's sizes on 64-bit Linux and the request numbers `videodev2.h` gives.
    #[test]
    fn structs_and_requests_match_the_kernel_abi() {
        assert_eq!(std::mem::size_of::<Capability>(), 104);
        assert_eq!(std::mem::size_of::<Format>(), 208);
        assert_eq!(std::mem::size_of::<RequestBuffers>(), 20);
        assert_eq!(std::mem::size_of::<Buffer>(), 88);
        assert_eq!(std::mem::offset_of!(Buffer, offset), 64);
        assert_eq!(std::mem::offset_of!(Buffer, sequence), 56);
        assert_eq!(QUERYCAP, 0x8068_5600);
        assert_eq!(S_FMT, 0xc0d0_5605);
        assert_eq!(REQBUFS, 0xc014_5608);
        assert_eq!(QUERYBUF, 0xc058_5609);
        assert_eq!(QBUF, 0xc058_560f);
        assert_eq!(DQBUF, 0xc058_5611);
        assert_eq!(STREAMON, 0x4004_5612);
        assert_eq!(STREAMOFF, 0x4004_5613);
        assert_eq!(YUYV, 0x5659_5559);
    }

    #[test]
    fn buffers_become_grey_images_and_a_short_one_is_refused() {
        let device = Path::new("/dev/video9");
        // 3×2 YUYV with a row padded to 8 bytes: Y U Y V Y U (pad 2).
        let yuyv = [10, 1, 20, 2, 30, 3, 0, 0, 40, 4, 50, 5, 60, 6, 0, 0];
        let layout = Layout { format: YUYV, width: 3, height: 2, stride: 8 };
        let g = gray_of(&yuyv, layout, device).unwrap();
        assert_eq!(g.pixels(), [10, 20, 30, 40, 50, 60]);
        let grey = [1, 2, 3, 9, 4, 5, 6, 9];
        let g = gray_of(&grey, Layout { format: GREY, width: 3, height: 2, stride: 4 }, device).unwrap();
        assert_eq!(g.pixels(), [1, 2, 3, 4, 5, 6]);
        let e = gray_of(&yuyv[..10], layout, device).unwrap_err();
        assert!(e.to_string().contains("/dev/video9: VIDIOC_DQBUF failed: a frame of 10 bytes, 14 expected"), "{e}");
        // MJPG: decoded, and a frame of another size than asked refused.
        let image = GrayImage::filled(16, 8, 77);
        let mut jpeg = Vec::new();
        image::ImageEncoder::write_image(
            image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 90),
            image.pixels(),
            16,
            8,
            image::ExtendedColorType::L8,
        )
        .unwrap();
        let g = gray_of(&jpeg, Layout { format: MJPG, width: 16, height: 8, stride: 0 }, device).unwrap();
        assert!(g.pixels().iter().all(|&p| p.abs_diff(77) <= 2));
        let e = gray_of(&jpeg, Layout { format: MJPG, width: 32, height: 8, stride: 0 }, device).unwrap_err();
        assert!(e.to_string().contains("an MJPG frame of 16×8, 32×8 asked"), "{e}");
        let e = gray_of(b"not a jpeg", Layout { format: MJPG, width: 16, height: 8, stride: 0 }, device).unwrap_err();
        assert!(e.to_string().starts_with("/dev/video9: not a readable PNG or JPEG image"), "{e}");
    }

    #[test]
    fn a_missing_device_and_a_file_that_is_no_camera_are_named() {
        let missing = Camera::open(Path::new("/dev/video-none-here"), 640, 480).err().expect("no such device");
        let text = missing.to_string();
        assert!(text.contains("/dev/video-none-here") && text.contains("No such file"), "{text}");
        let null = Camera::open(Path::new("/dev/null"), 640, 480).err().expect("/dev/null is no camera");
        assert!(matches!(null, DeviceError::NotCapture { .. }), "{null}");
        assert!(null.to_string().contains("/dev/null: not a video capture device"), "{null}");
    }
}
