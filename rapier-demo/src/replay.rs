//! The 3D replay: the trajectory file the three.js page (`rapier-demo/replay/`) plays, and a
//! tiny static file server for that page (std only, GET, no directory listing).

use crate::car::{CarParams, Corner};
use crate::record::CarRecord;
use crate::road::TwoTrackRoad;
use crate::DemoError;
use serde::Serialize;
use std::io::{BufRead, BufReader, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::path::{Component, Path, PathBuf};

/// Frame rate of the replay file \[Hz\].
pub const REPLAY_RATE: f64 = 60.0;
/// Road sample spacing in the replay file \[m\].
pub const ROAD_SPACING: f64 = 0.05;
/// Read and write timeout of one connection of [`ReplayServer`].
pub const CONNECTION_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(5);

/// The car's dimensions for drawing.
#[derive(Debug, Clone, Serialize)]
pub struct ReplayCar {
    /// Wheelbase \[m\].
    pub wheelbase: f64,
    /// Track \[m\].
    pub track: f64,
    /// Wheel radius \[m\].
    pub wheel_radius: f64,
    /// Strut mounts in the chassis frame, fl, fr, rl, rr \[m\].
    pub mounts: [[f64; 3]; 4],
}

/// The road for drawing: heights of both tracks on a regular grid in world x.
#[derive(Debug, Clone, Serialize)]
pub struct ReplayRoad {
    /// World x of the first sample \[m\].
    pub x0: f64,
    /// Spacing \[m\].
    pub dx: f64,
    /// World z of the left and right track centres \[m\].
    pub track_z: [f64; 2],
    /// Left track heights \[m\].
    pub left: Vec<f64>,
    /// Right track heights \[m\].
    pub right: Vec<f64>,
}

/// One frame: chassis pose and wheel centres.
#[derive(Debug, Clone, Serialize)]
pub struct ReplayFrame {
    /// Time \[s\].
    pub t: f64,
    /// Chassis position \[m\].
    pub p: [f64; 3],
    /// Chassis rotation quaternion (x, y, z, w).
    pub q: [f64; 4],
    /// Wheel centres fl, fr, rl, rr \[m\].
    pub w: [[f64; 3]; 4],
    /// Tyre normal forces fl, fr, rl, rr \[N\].
    pub n: [f64; 4],
    /// Sprung displacement z at each corner, fl, fr, rl, rr \[m\] (the per-corner plots).
    pub z: [f64; 4],
}

/// One frame of the ghost (the ray-cast twin): its chassis pose.
#[derive(Debug, Clone, Serialize)]
pub struct ReplayPose {
    /// Time \[s\].
    pub t: f64,
    /// Chassis position \[m\].
    pub p: [f64; 3],
    /// Chassis rotation quaternion (x, y, z, w).
    pub q: [f64; 4],
}

/// The replay file.
#[derive(Debug, Clone, Serialize)]
pub struct Replay {
    /// Title shown on the page.
    pub title: String,
    /// The car.
    pub car: ReplayCar,
    /// The road.
    pub road: ReplayRoad,
    /// Frames at [`REPLAY_RATE`].
    pub frames: Vec<ReplayFrame>,
    /// The ray-cast twin's chassis at the same rate, drawn as a translucent ghost (empty if it
    /// was not run).
    pub ghost: Vec<ReplayPose>,
}

/// The sample indices of `time` at [`REPLAY_RATE`].
fn replay_samples(time: &[f64]) -> Vec<usize> {
    let mut out = Vec::new();
    let mut next = 0.0;
    for (i, t) in time.iter().enumerate() {
        if *t + 1e-9 < next {
            continue;
        }
        next += 1.0 / REPLAY_RATE;
        out.push(i);
    }
    out
}

impl Replay {
    /// Builds the replay of `rec` (sampled down to [`REPLAY_RATE`]).
    pub fn new(title: &str, car: &CarParams, road: &TwoTrackRoad, rec: &CarRecord) -> Self {
        let frames = replay_samples(&rec.time)
            .into_iter()
            .map(|i| ReplayFrame {
                t: rec.time[i],
                p: rec.chassis_translation[i],
                q: rec.chassis_rotation[i],
                w: Corner::ALL.map(|c| rec.wheels[c.index()][i]),
                n: Corner::ALL.map(|c| rec.tyre_normal[c.index()][i]),
                z: Corner::ALL.map(|c| rec.corners[c.index()].outputs[i].z),
            })
            .collect();
        let x_end = rec
            .chassis_translation
            .last()
            .map_or(10.0, |p| p[0] + car.wheelbase + 10.0);
        let x0 = -car.wheelbase - 10.0;
        let n = ((x_end - x0) / ROAD_SPACING).ceil() as usize + 1;
        let xs = (0..n).map(|i| x0 + i as f64 * ROAD_SPACING);
        let left = xs.clone().map(|x| road.height(true, x)).collect();
        let right = xs.map(|x| road.height(false, x)).collect();
        Self {
            title: title.to_string(),
            car: ReplayCar {
                wheelbase: car.wheelbase,
                track: car.track,
                wheel_radius: car.wheel_radius,
                mounts: Corner::ALL.map(|c| car.mount_local(c)),
            },
            road: ReplayRoad {
                x0,
                dx: ROAD_SPACING,
                track_z: [-0.5 * car.track, 0.5 * car.track],
                left,
                right,
            },
            frames,
            ghost: Vec::new(),
        }
    }

    /// The same replay with `twin` (the ray-cast car on the same road) as its ghost.
    pub fn with_ghost(mut self, twin: &CarRecord) -> Self {
        self.ghost = replay_samples(&twin.time)
            .into_iter()
            .map(|i| ReplayPose {
                t: twin.time[i],
                p: twin.chassis_translation[i],
                q: twin.chassis_rotation[i],
            })
            .collect();
        self
    }

    /// Writes the replay as JSON.
    pub fn write(&self, path: &Path) -> Result<(), DemoError> {
        let f = std::io::BufWriter::new(std::fs::File::create(path)?);
        serde_json::to_writer(f, self).map_err(|e| DemoError::Io(e.into()))
    }
}

fn content_type(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" | "mjs" => "text/javascript; charset=utf-8",
        "json" => "application/json",
        "png" => "image/png",
        "css" => "text/css",
        _ => "application/octet-stream",
    }
}

/// A static file server for the replay page: files under `root`, and `/trajectory.json` from
/// `trajectory` when given.
#[derive(Debug, Clone)]
pub struct ReplayServer {
    /// The page's folder.
    pub root: PathBuf,
    /// The trajectory served as `/trajectory.json` (otherwise `root/trajectory.json`).
    pub trajectory: Option<PathBuf>,
}

impl ReplayServer {
    /// Maps a request path to a file, refusing anything that leaves `root`.
    pub fn resolve(&self, url_path: &str) -> Option<PathBuf> {
        let path = url_path.split(['?', '#']).next().unwrap_or("/");
        if path == "/trajectory.json" {
            if let Some(t) = &self.trajectory {
                return Some(t.clone());
            }
        }
        let rel = path.trim_start_matches('/');
        let rel = if rel.is_empty() { "index.html" } else { rel };
        let rel = Path::new(rel);
        if rel.components().any(|c| !matches!(c, Component::Normal(_))) {
            return None;
        }
        Some(self.root.join(rel))
    }

    fn handle(&self, stream: TcpStream) -> std::io::Result<()> {
        let mut reader = BufReader::new(stream.try_clone()?);
        let mut line = String::new();
        reader.read_line(&mut line)?;
        // Drain the headers.
        let mut header = String::new();
        while reader.read_line(&mut header)? > 2 {
            header.clear();
        }
        let mut parts = line.split_whitespace();
        let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or("/"));
        let mut out = stream;
        let file = if method == "GET" {
            self.resolve(target).filter(|p| p.is_file())
        } else {
            None
        };
        match file.and_then(|p| std::fs::read(&p).ok().map(|b| (p, b))) {
            Some((p, body)) => {
                write!(
                    out,
                    "HTTP/1.1 200 OK\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n",
                    content_type(&p),
                    body.len()
                )?;
                out.write_all(&body)?;
            }
            None => {
                let msg = b"not found";
                write!(
                    out,
                    "HTTP/1.1 404 Not Found\r\nContent-Type: text/plain\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                    msg.len()
                )?;
                out.write_all(msg)?;
            }
        }
        out.flush()
    }

    /// Binds `addr` (port 0 picks a free one) and serves on a background thread.
    pub fn spawn(self, addr: &str) -> std::io::Result<SocketAddr> {
        let listener = TcpListener::bind(addr)?;
        let local = listener.local_addr()?;
        std::thread::spawn(move || self.serve_on(listener));
        Ok(local)
    }

    /// Serves requests on `listener` forever, each connection on its own thread with read and
    /// write timeouts ([`CONNECTION_TIMEOUT`]): an idle connection (a browser's preconnect that
    /// never sends a request) neither blocks other requests nor holds a thread for long.
    pub fn serve_on(&self, listener: TcpListener) {
        for stream in listener.incoming().flatten() {
            let server = self.clone();
            std::thread::spawn(move || {
                // A broken or idle connection only affects that request.
                let timeouts = stream
                    .set_read_timeout(Some(CONNECTION_TIMEOUT))
                    .and_then(|()| stream.set_write_timeout(Some(CONNECTION_TIMEOUT)));
                if timeouts.is_ok() {
                    let _ = server.handle(stream);
                }
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn server_refuses_paths_that_leave_its_folder() {
        let s = ReplayServer {
            root: PathBuf::from("/srv/replay"),
            trajectory: Some(PathBuf::from("/tmp/run.json")),
        };
        assert_eq!(
            s.resolve("/"),
            Some(PathBuf::from("/srv/replay/index.html"))
        );
        assert_eq!(
            s.resolve("/main.js?x=1"),
            Some(PathBuf::from("/srv/replay/main.js"))
        );
        assert_eq!(
            s.resolve("/trajectory.json"),
            Some(PathBuf::from("/tmp/run.json"))
        );
        assert_eq!(s.resolve("/../etc/passwd"), None);
        assert_eq!(s.resolve("/a/../../b"), None);
    }

    /// GET `path` from `addr` on a fresh connection; the whole response.
    fn get(addr: SocketAddr, path: &str) -> String {
        use std::io::Read;
        let mut c = TcpStream::connect(addr).unwrap();
        c.set_read_timeout(Some(std::time::Duration::from_secs(3)))
            .unwrap();
        write!(c, "GET {path} HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
        let mut out = String::new();
        c.read_to_string(&mut out).expect("a response within 3 s");
        out
    }

    #[test]
    fn an_idle_connection_does_not_block_the_next_request() {
        let dir = std::env::temp_dir().join(format!("rapier-demo-server-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("index.html"), "hello").unwrap();
        let addr = ReplayServer {
            root: dir.clone(),
            trajectory: None,
        }
        .spawn("127.0.0.1:0")
        .unwrap();
        // A preconnect: open, send nothing, keep it open. Another with half a request line.
        let idle = TcpStream::connect(addr).unwrap();
        let mut half = TcpStream::connect(addr).unwrap();
        write!(half, "GET /ind").unwrap();
        let t0 = std::time::Instant::now();
        let body = get(addr, "/");
        assert!(body.starts_with("HTTP/1.1 200 OK"), "{body}");
        assert!(body.ends_with("hello"), "{body}");
        assert!(get(addr, "/missing").starts_with("HTTP/1.1 404"));
        assert!(t0.elapsed() < std::time::Duration::from_secs(2));
        drop((idle, half));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
