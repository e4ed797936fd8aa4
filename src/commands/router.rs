//! `grail router`: a Zenoh router where the roles of runs on several
//! machines meet, plain or (`--secure`) with mutual TLS and access control
//! by role; it serves until SIGINT.

use crate::actors::cli::NetFlags;
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct RouterArgs {
    /// Endpoint to listen on (repeatable; default tcp/0.0.0.0:7447 unless the config file says).
    #[arg(long, value_name = "ENDPOINT")]
    listen: Vec<String>,
    /// A Zenoh JSON5 configuration file; --listen overrides its endpoints.
    #[arg(long, value_name = "FILE")]
    zenoh_config: Option<PathBuf>,
    /// Mutual TLS with the certificates in DIR (from `grail certs`) and access
    /// control by role; QUIC endpoints only (default quic/0.0.0.0:7448).
    #[arg(long, value_name = "DIR", conflicts_with = "zenoh_config")]
    secure: Option<PathBuf>,
}

/// `grail router`.
pub fn router(args: RouterArgs) -> Result<()> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    let mut listen = args.listen;
    if listen.is_empty() && args.zenoh_config.is_none() {
        listen.push(if args.secure.is_some() {
            "quic/0.0.0.0:7448".into()
        } else {
            "tcp/0.0.0.0:7447".into()
        });
    }
    runtime.block_on(async {
        let config = match &args.secure {
            Some(dir) => crate::actors::secure::router_config(dir, &listen)?,
            None => {
                let net = NetFlags {
                    listen: listen.clone(),
                    zenoh_config: args.zenoh_config,
                    ..Default::default()
                };
                let mut config = crate::actors::session::config(&net, false)?;
                config
                    .insert_json5("mode", "\"router\"")
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                config
            }
        };
        let session = zenoh::open(config)
            .await
            .map_err(|e| anyhow::anyhow!("cannot start the router: {e}"))?;
        eprintln!(
            "grail router listening on {}{}; Ctrl-C to stop",
            if listen.is_empty() {
                "the config file's endpoints".to_string()
            } else {
                listen.join(", ")
            },
            if args.secure.is_some() {
                " (mutual TLS, access control by role)"
            } else {
                ""
            }
        );
        tokio::signal::ctrl_c().await?;
        crate::actors::session::close(session).await;
        Ok(())
    })
}
