//! IPC latency, perception → executor: a `TagPoses` frame (3.1 KB) from one process to
//! another, one way, through iceoryx2 and, in the same run, through a Unix domain socket
//! carrying the same bytes. The sender (this binary re-run as a child) stamps each frame
//! with the wall clock, both processes reading the same clock, and sends at 1 kHz; the
//! receiver busy-polls (one busy process on this 2-core machine, never two) and takes the
//! difference. 100,000 frames per transport.
//!
//! cargo bench -p shm-types --bench ipc_latency

use shm_types::process;
use shm_types::TagPoses;
use std::io::{Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

const FRAMES: u64 = 100_000;
const ROLE: &str = "PHIM_IPC_BENCH_SENDER";

fn now_ns() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64)
}

fn frame(seq: u64) -> TagPoses {
    let mut f = TagPoses::empty(seq, now_ns());
    f.count = 8;
    f
}

fn as_bytes(f: &TagPoses) -> &[u8] {
    // SAFETY: TagPoses is #[repr(C)] plain data (integers and floats, no padding holes that
    // matter for a byte copy); the bytes are only read back into a TagPoses.
    unsafe { std::slice::from_raw_parts((f as *const TagPoses).cast::<u8>(), std::mem::size_of::<TagPoses>()) }
}

fn pace(k: u64, start: std::time::Instant) {
    let next = start + Duration::from_micros(1000 * k);
    while std::time::Instant::now() < next {
        std::thread::sleep(Duration::from_micros(50));
    }
}

fn sender(kind: &str, name: &str) {
    let start = std::time::Instant::now();
    match kind {
        "iceoryx2" => {
            let node = process::node().unwrap();
            let service = process::service::<TagPoses>(&node, name).unwrap();
            let publisher = service.publisher_builder().create().unwrap();
            std::thread::sleep(Duration::from_millis(300));
            for k in 1..=FRAMES {
                pace(k, start);
                publisher.loan_uninit().unwrap().write_payload(frame(k)).send().unwrap();
            }
        }
        _ => {
            let mut stream = UnixStream::connect(name).unwrap();
            for k in 1..=FRAMES {
                pace(k, start);
                stream.write_all(as_bytes(&frame(k))).unwrap();
            }
        }
    }
}

fn report(kind: &str, mut lat: Vec<f64>) {
    lat.sort_by(f64::total_cmp);
    let q = |p: f64| lat[((lat.len() as f64 - 1.0) * p) as usize];
    println!(
        "| {kind} | {} | {:.1} | {:.1} | {:.1} | {:.1} |",
        lat.len(),
        q(0.5),
        q(0.99),
        q(0.999),
        lat[lat.len() - 1]
    );
}

fn main() {
    if let Ok(role) = std::env::var(ROLE) {
        let (kind, name) = role.split_once('|').unwrap();
        sender(kind, name);
        return;
    }
    let exe = std::env::current_exe().unwrap();
    let tag = format!("phim-ipc-bench-{}", std::process::id());
    println!("| transport | frames | p50 (µs) | p99 (µs) | p99.9 (µs) | max (µs) |");
    println!("|---|---|---|---|---|---|");

    // iceoryx2: the receiver's subscriber exists before the sender starts.
    let name = format!("{tag}/tag_poses");
    let node = process::node().unwrap();
    let service = process::service::<TagPoses>(&node, &name).unwrap();
    let subscriber = service.subscriber_builder().buffer_size(process::BUFFER).create().unwrap();
    let mut child = std::process::Command::new(&exe)
        .env(ROLE, format!("iceoryx2|{name}"))
        .env("IOX2_LOG_LEVEL", "Error")
        .spawn()
        .unwrap();
    let mut lat = Vec::with_capacity(FRAMES as usize);
    let mut last = 0;
    while last < FRAMES {
        if let Some(sample) = subscriber.receive().unwrap() {
            let t = now_ns();
            lat.push((t.saturating_sub(sample.stamp_ns)) as f64 / 1e3);
            last = sample.seq;
        } else if child.try_wait().unwrap().is_some() {
            break;
        }
    }
    child.wait().unwrap();
    report("iceoryx2 (busy-polling subscriber)", lat);

    // Unix domain socket, the same bytes, a non-blocking busy-polling reader.
    let path = std::env::temp_dir().join(format!("{tag}.sock"));
    let _ = std::fs::remove_file(&path);
    let listener = UnixListener::bind(&path).unwrap();
    let mut child = std::process::Command::new(&exe).env(ROLE, format!("uds|{}", path.display())).spawn().unwrap();
    let (mut stream, _) = listener.accept().unwrap();
    stream.set_nonblocking(true).unwrap();
    let size = std::mem::size_of::<TagPoses>();
    let mut buf = vec![0u8; size];
    let (mut filled, mut lat) = (0, Vec::with_capacity(FRAMES as usize));
    while (lat.len() as u64) < FRAMES {
        match stream.read(&mut buf[filled..]) {
            Ok(0) => break,
            Ok(n) => {
                filled += n;
                if filled == size {
                    let t = now_ns();
                    // SAFETY: `buf` holds exactly one TagPoses written by as_bytes.
                    let f: TagPoses = unsafe { std::ptr::read_unaligned(buf.as_ptr().cast()) };
                    lat.push((t.saturating_sub(f.stamp_ns)) as f64 / 1e3);
                    filled = 0;
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
            Err(e) => panic!("{e}"),
        }
    }
    child.wait().unwrap();
    let _ = std::fs::remove_file(&path);
    report("Unix domain socket (busy-polling reader)", lat);
}
