//! Where a recording goes: a viewer spawned here, a viewer listening
//! elsewhere, an `.rrd` file, or nowhere; parsed from `spawn`,
//! `connect[=URL]`, `save=FILE` and `off`.

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

/// The default address of a listening viewer (`rerun` listens there).
pub const DEFAULT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// Application id of every grail recording (the viewer groups by it).
pub const APP_ID: &str = "grail";

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// Start a viewer (`rerun` on PATH) and stream to it.
    Spawn,
    /// Stream to a viewer already listening at this URL.
    Connect(String),
    /// Write an `.rrd` file.
    Save(PathBuf),
    /// No logging at all.
    Off,
}

impl FromStr for Target {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.split_once('=') {
            None if s == "spawn" => Ok(Target::Spawn),
            None if s == "off" => Ok(Target::Off),
            None if s == "connect" => Ok(Target::Connect(DEFAULT_URL.to_string())),
            Some(("connect", url)) if !url.is_empty() => Ok(Target::Connect(url.to_string())),
            Some(("save", file)) if !file.is_empty() => Ok(Target::Save(file.into())),
            _ => Err(format!(
                "`{s}` is not a Rerun target: expected spawn, connect, connect=URL, save=FILE or off"
            )),
        }
    }
}

impl fmt::Display for Target {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Target::Spawn => write!(f, "a spawned viewer"),
            Target::Connect(url) => write!(f, "the viewer at {url}"),
            Target::Save(p) => write!(f, "{}", p.display()),
            Target::Off => write!(f, "nowhere"),
        }
    }
}

impl Target {
    /// Open a recording stream to this target. Its blueprint is sent with
    /// the run's first event ([`super::blueprint::send`]), which says what
    /// the 3D view must frame.
    pub fn open(&self, name: &str) -> rerun::RecordingStreamResult<rerun::RecordingStream> {
        let b = rerun::RecordingStreamBuilder::new(APP_ID).recording_name(name);
        match self {
            Target::Spawn => b.spawn(),
            Target::Connect(url) => b.connect_grpc_opts(url.clone()),
            Target::Save(path) => b.save(path),
            Target::Off => Ok(rerun::RecordingStream::disabled()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_parse() {
        assert_eq!("spawn".parse(), Ok(Target::Spawn));
        assert_eq!(
            "connect".parse(),
            Ok(Target::Connect(DEFAULT_URL.to_string()))
        );
        assert_eq!(
            "connect=rerun+http://10.0.0.2:9876/proxy".parse(),
            Ok(Target::Connect("rerun+http://10.0.0.2:9876/proxy".into()))
        );
        assert_eq!("save=x.rrd".parse(), Ok(Target::Save("x.rrd".into())));
        assert_eq!("off".parse(), Ok(Target::Off));
        for bad in ["", "save", "save=", "connect=", "view", "spawn=1"] {
            let e = bad.parse::<Target>().unwrap_err();
            assert!(e.contains("save=FILE"), "{bad}: {e}");
        }
    }
}
