//! `grail certs`: a CA and one certificate per role for `--secure`, and a
//! line saying what to copy where.

use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct CertsArgs {
    /// Folder for ca.pem, <role>.pem and <role>-key.pem (keys mode 0600).
    #[arg(long)]
    out: PathBuf,
    /// Host names and addresses the router's certificate is valid for.
    #[arg(long, value_delimiter = ',', default_value = "localhost,127.0.0.1")]
    hosts: Vec<String>,
    /// Days the certificates are valid.
    #[arg(long, default_value_t = 365)]
    days: u32,
}

/// `grail certs`.
pub fn certs(args: CertsArgs) -> Result<()> {
    let files = crate::actors::certs::write(&args.out, &args.hosts, args.days)?;
    say!(
        "wrote {} files into {} (router valid for {}, {} days); copy ca.pem and a role's \
         <role>.pem and <role>-key.pem to each machine",
        files.len(),
        args.out.display(),
        args.hosts.join(", "),
        args.days
    );
    Ok(())
}
