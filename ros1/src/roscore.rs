//! A ROS master of its own, for tests and trials on one machine: `roscore -p PORT` on a
//! free port, with a ROS_HOME of its own, stopped (with everything it started) when
//! dropped or when this process dies.

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub struct Roscore {
    child: Child,
    /// `http://127.0.0.1:PORT/`.
    pub uri: String,
    home: PathBuf,
}

impl Roscore {
    /// Starts roscore and waits (up to 15 s) until its master answers.
    pub fn start() -> Result<Roscore, String> {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .map_err(|e| format!("finding a free port: {e}"))?
            .port();
        let home = std::env::temp_dir().join(format!("phim-roscore-{}-{port}", std::process::id()));
        std::fs::create_dir_all(&home).map_err(|e| format!("{}: {e}", home.display()))?;
        let uri = format!("http://127.0.0.1:{port}/");
        let mut command = Command::new("roscore");
        command
            .args(["-p", &port.to_string()])
            .env("ROS_HOME", &home)
            .env("ROS_MASTER_URI", &uri)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null());
        // SAFETY: setpgid and prctl are async-signal-safe: a group of its own (stopped
        // whole in drop), and a SIGTERM to it if this process dies first.
        unsafe {
            use std::os::unix::process::CommandExt;
            command.pre_exec(|| {
                libc::setpgid(0, 0);
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
                Ok(())
            });
        }
        let child = command.spawn().map_err(|e| {
            format!("starting roscore: {e} (Debian: apt-get install ros-core python3-rospy; .ci/run installs it)")
        })?;
        let mut core = Roscore { child, uri, home };
        let master = crate::http::Uri::parse(&core.uri)?;
        let started = Instant::now();
        loop {
            if crate::http::call(&master, "getPid", &["/phim_roscore_check".into()]).is_ok() {
                return Ok(core);
            }
            if let Ok(Some(status)) = core.child.try_wait() {
                return Err(format!("roscore exited ({status}) before its master answered"));
            }
            if started.elapsed() > Duration::from_secs(15) {
                return Err(format!("roscore's master did not answer at {} within 15 s", core.uri));
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// The master's environment for a child process (ROS_MASTER_URI, ROS_HOME).
    pub fn env(&self) -> [(&'static str, String); 2] {
        [("ROS_MASTER_URI", self.uri.clone()), ("ROS_HOME", self.home.display().to_string())]
    }
}

impl Roscore {
    /// roscore's own process id (the group it leads has the same).
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// The processes still running that this master's roscore started: each names the
    /// master's ROS_HOME in its log argument.
    pub fn processes(&self) -> Vec<libc::pid_t> {
        let home = self.home.display().to_string();
        let Ok(entries) = std::fs::read_dir("/proc") else { return Vec::new() };
        entries
            .filter_map(|e| e.ok()?.file_name().to_str()?.parse::<libc::pid_t>().ok())
            .filter(|pid| {
                let cmdline = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
                String::from_utf8_lossy(&cmdline).contains(&home)
            })
            .collect()
    }
}

impl Drop for Roscore {
    fn drop(&mut self) {
        // roslaunch starts the master and rosout in sessions of their own: if roscore is
        // gone before it stops them (killed, or slower than the wait below), the group's
        // signal does not reach them, and they would outlive the test.
        let strays = self.processes();
        let group = self.child.id() as libc::pid_t;
        // SAFETY: signals to the process group roscore leads (its own, set at spawn).
        unsafe { libc::kill(-group, libc::SIGINT) };
        let until = Instant::now() + Duration::from_secs(5);
        while matches!(self.child.try_wait(), Ok(None)) && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(20));
        }
        // SAFETY: as above; whatever is left of the group.
        unsafe { libc::kill(-group, libc::SIGKILL) };
        let _ = self.child.wait();
        let still = self.processes();
        for pid in strays.into_iter().filter(|pid| still.contains(pid)) {
            // SAFETY: a plain signal to a process that still names this master's home.
            unsafe { libc::kill(pid, libc::SIGKILL) };
        }
        let _ = std::fs::remove_dir_all(&self.home);
    }
}
