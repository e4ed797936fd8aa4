//! `grail certs`: the certificate authority and the role certificates that
//! `--secure` runs on.
//!
//! This module exists so that securing a run is one command instead of a page
//! of openssl: mutual TLS needs a CA every process trusts and a certificate
//! per process, and Zenoh's access control tells roles apart by the common
//! name (CN) of the certificate a client presents. So each role gets its own
//! certificate with the role as CN (`sim`, `expert`, `selector`, `logger`,
//! `router`), and the router's is also valid for the host names and
//! addresses clients reach it by. The CA's private key is used once, in
//! memory, and never written: whoever holds a directory made here can join a
//! run in its roles but cannot mint new certificates; to add or replace one,
//! make a new set. Everything is built with rcgen (ECDSA P-256, ring).

use anyhow::{Context, Result, bail};
use rcgen::{
    BasicConstraints, CertificateParams, DnType, ExtendedKeyUsagePurpose, IsCa, Issuer, KeyPair,
    KeyUsagePurpose,
};
use std::path::{Path, PathBuf};

/// Every certificate `grail certs` writes, by common name.
pub const ROLES: [&str; 5] = ["router", "sim", "expert", "selector", "logger"];

/// The CA's common name.
pub const CA_NAME: &str = "grail-ca";

/// `DIR/ca.pem`
pub fn ca_file(dir: &Path) -> PathBuf {
    dir.join("ca.pem")
}

/// `DIR/<role>.pem`
pub fn cert_file(dir: &Path, role: &str) -> PathBuf {
    dir.join(format!("{role}.pem"))
}

/// `DIR/<role>-key.pem`
pub fn key_file(dir: &Path, role: &str) -> PathBuf {
    dir.join(format!("{role}-key.pem"))
}

fn validity(days: u32) -> Result<(time::OffsetDateTime, time::OffsetDateTime)> {
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .context("the clock is before 1970")?
        .as_secs();
    let now = time::OffsetDateTime::from_unix_timestamp(now as i64)?;
    // An hour back, for clocks of the machines that disagree a little.
    Ok((
        now - time::Duration::hours(1),
        now + time::Duration::days(i64::from(days)),
    ))
}

/// Write `ca.pem` and, for every role, `<role>.pem` and `<role>-key.pem`
/// (mode 0600) into `out`; the router's certificate names `hosts` (DNS names
/// or IP addresses). Refuses to overwrite an existing set. Returns the files
/// written.
pub fn write(out: &Path, hosts: &[String], days: u32) -> Result<Vec<PathBuf>> {
    if days == 0 {
        bail!("--days must be at least 1");
    }
    if hosts.is_empty() {
        bail!("--hosts: the router needs at least one host name or address");
    }
    // rcgen takes any ASCII as a DNS name: refuse what no resolver would.
    for h in hosts {
        let dns = !h.is_empty()
            && h.split('.').all(|label| {
                !label.is_empty()
                    && !label.starts_with('-')
                    && label.chars().all(|c| c.is_ascii_alphanumeric() || c == '-')
            });
        if !dns && h.parse::<std::net::IpAddr>().is_err() {
            bail!("--hosts: `{h}` is neither a host name nor an IP address");
        }
    }
    if ca_file(out).exists() {
        bail!(
            "{} exists: remove the old set first (certificates of two CAs do not mix)",
            ca_file(out).display()
        );
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let (not_before, not_after) = validity(days)?;

    let mut ca = CertificateParams::new(Vec::<String>::new())?;
    ca.distinguished_name = rcgen::DistinguishedName::new();
    ca.distinguished_name.push(DnType::CommonName, CA_NAME);
    ca.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
    ca.key_usages = vec![
        KeyUsagePurpose::KeyCertSign,
        KeyUsagePurpose::CrlSign,
        KeyUsagePurpose::DigitalSignature,
    ];
    ca.not_before = not_before;
    ca.not_after = not_after;
    let ca_key = KeyPair::generate()?;
    let ca_cert = ca.self_signed(&ca_key)?;
    let issuer = Issuer::new(ca, ca_key);

    let mut written = Vec::new();
    write_file(&ca_file(out), ca_cert.pem().as_bytes(), false)?;
    written.push(ca_file(out));
    for role in ROLES {
        let names = if role == "router" {
            hosts.to_vec()
        } else {
            Vec::new()
        };
        let mut p = CertificateParams::new(names)
            .with_context(|| format!("--hosts {}: not host names or addresses", hosts.join(",")))?;
        p.distinguished_name = rcgen::DistinguishedName::new();
        p.distinguished_name.push(DnType::CommonName, role);
        p.key_usages = vec![KeyUsagePurpose::DigitalSignature];
        p.extended_key_usages = if role == "router" {
            vec![
                ExtendedKeyUsagePurpose::ServerAuth,
                ExtendedKeyUsagePurpose::ClientAuth,
            ]
        } else {
            vec![ExtendedKeyUsagePurpose::ClientAuth]
        };
        p.use_authority_key_identifier_extension = true;
        p.not_before = not_before;
        p.not_after = not_after;
        let key = KeyPair::generate()?;
        let cert = p.signed_by(&key, &issuer)?;
        write_file(&cert_file(out, role), cert.pem().as_bytes(), false)?;
        write_file(&key_file(out, role), key.serialize_pem().as_bytes(), true)?;
        written.push(cert_file(out, role));
        written.push(key_file(out, role));
    }
    Ok(written)
}

fn write_file(path: &Path, bytes: &[u8], secret: bool) -> Result<()> {
    use std::io::Write;
    let mut o = std::fs::OpenOptions::new();
    o.write(true).create(true).truncate(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::{OpenOptionsExt, PermissionsExt};
        o.mode(if secret { 0o600 } else { 0o644 });
        let mut f = o
            .open(path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        // `mode` applies only to a new file: make an old one private too.
        f.set_permissions(std::fs::Permissions::from_mode(if secret {
            0o600
        } else {
            0o644
        }))?;
        f.write_all(bytes)?;
    }
    #[cfg(not(unix))]
    {
        let _ = secret;
        o.open(path)?.write_all(bytes)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_a_ca_and_a_private_key_and_certificate_per_role() {
        let dir = std::env::temp_dir().join(format!("grail-certs-unit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let hosts = vec!["localhost".to_string(), "127.0.0.1".to_string()];
        let files = write(&dir, &hosts, 2).unwrap();
        assert_eq!(files.len(), 1 + 2 * ROLES.len());
        let ca = std::fs::read_to_string(ca_file(&dir)).unwrap();
        assert!(ca.starts_with("-----BEGIN CERTIFICATE-----"), "{ca}");
        for role in ROLES {
            let cert = std::fs::read_to_string(cert_file(&dir, role)).unwrap();
            assert!(cert.starts_with("-----BEGIN CERTIFICATE-----"));
            assert_ne!(cert, ca);
            let key = std::fs::read_to_string(key_file(&dir, role)).unwrap();
            assert!(key.starts_with("-----BEGIN PRIVATE KEY-----"));
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                let mode = std::fs::metadata(key_file(&dir, role))
                    .unwrap()
                    .permissions()
                    .mode();
                assert_eq!(mode & 0o777, 0o600, "{role}-key.pem");
            }
        }
        // A second set into the same folder is refused, not mixed in.
        assert!(write(&dir, &hosts, 2).is_err());
        assert!(write(&dir.join("bad"), &["not a host!".into()], 2).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
