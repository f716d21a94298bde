//! `graspflow certs init`: a certificate authority of the deployment's own and a certificate per
//! host and for the operator, for the mutual TLS between hosts (`bus.zenoh.tls`), made with
//! rcgen; and `graspflow acl`: the access-control rules a host's router derives from the graph.

use anyhow::{bail, Context, Result};
use graspflow_launch::certs::{Identities, IDENTITIES_FILE};
use rcgen::{
    BasicConstraints, CertificateParams, DnType, ExtendedKeyUsagePurpose, IsCa, Issuer, KeyPair,
    KeyUsagePurpose,
};
use std::path::{Path, PathBuf};

/// Make the certificates for mutual TLS between the hosts of a pipeline.
#[derive(clap::Subcommand, Debug)]
pub enum CertsCommand {
    /// A CA and one certificate per host (and for the operator) in a new folder.
    Init {
        #[arg(long)]
        out: PathBuf,
        /// The hosts of the pipeline (its nodes' `host:`), comma-separated.
        #[arg(long, value_delimiter = ',', required = true)]
        hosts: Vec<String>,
        /// The identity that may publish the graph's external topics (`topic pub`, the e-stop).
        #[arg(long)]
        operator: Option<String>,
        /// How long the certificates are valid.
        #[arg(long, default_value_t = 365)]
        days: u32,
    },
}

impl CertsCommand {
    pub fn run(self) -> Result<()> {
        let Self::Init { out, hosts, operator, days } = self;
        let identities = Identities { hosts, operator };
        check_names(&identities)?;
        init(&out, &identities, days)?;
        println!("certificates in {}:", out.display());
        println!("  ca.pem            the deployment's CA (every host needs it); ca.key signs new ones: keep it off the robot");
        for name in identities.hosts.iter().chain(&identities.operator) {
            println!("  {name}.pem {name}.key   for {name} only (with ca.pem and {IDENTITIES_FILE})");
        }
        Ok(())
    }
}

fn check_names(identities: &Identities) -> Result<()> {
    let mut seen = std::collections::BTreeSet::new();
    for name in identities.hosts.iter().chain(&identities.operator) {
        let fine =
            !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
        if !fine || name == "ca" {
            bail!("identity {name:?}: use letters, digits, '-' and '_' (and not \"ca\")");
        }
        if !seen.insert(name) {
            bail!("identity {name:?} is named twice");
        }
    }
    Ok(())
}

fn init(out: &Path, identities: &Identities, days: u32) -> Result<()> {
    if out.join("ca.pem").exists() {
        bail!("{} already holds a CA: certificates are made once per deployment (remove the folder to start again)", out.display());
    }
    std::fs::create_dir_all(out).with_context(|| out.display().to_string())?;
    let (ca_params, ca_key) = (authority(days)?, KeyPair::generate()?);
    let ca = ca_params.self_signed(&ca_key)?;
    write(&out.join("ca.pem"), &ca.pem(), false)?;
    write(&out.join("ca.key"), &ca_key.serialize_pem(), true)?;
    let issuer = Issuer::new(ca_params, ca_key);
    for name in identities.hosts.iter().chain(&identities.operator) {
        let key = KeyPair::generate()?;
        let certificate = leaf(name, days)?.signed_by(&key, &issuer)?;
        write(&out.join(format!("{name}.pem")), &certificate.pem(), false)?;
        write(&out.join(format!("{name}.key")), &key.serialize_pem(), true)?;
    }
    write(&out.join(IDENTITIES_FILE), &serde_json::to_string_pretty(identities)?, false)
}

fn validity(params: &mut CertificateParams, days: u32) {
    let now = std::time::SystemTime::now();
    params.not_before = (now - std::time::Duration::from_secs(3600)).into();
    params.not_after = (now + std::time::Duration::from_secs(u64::from(days) * 86_400)).into();
}

fn authority(days: u32) -> Result<CertificateParams> {
    let mut params = CertificateParams::default();
    params.distinguished_name.push(DnType::CommonName, "graspflow deployment CA");
    params.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
    params.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
    validity(&mut params, days);
    Ok(params)
}

/// A certificate whose common name is the identity the access control names; both a server's
/// and a client's, since routers listen and connect.
fn leaf(name: &str, days: u32) -> Result<CertificateParams> {
    let mut params = CertificateParams::new(vec![name.to_string()])?;
    params.distinguished_name.push(DnType::CommonName, name);
    params.key_usages = vec![KeyUsagePurpose::DigitalSignature, KeyUsagePurpose::KeyEncipherment];
    params.extended_key_usages =
        vec![ExtendedKeyUsagePurpose::ServerAuth, ExtendedKeyUsagePurpose::ClientAuth];
    validity(&mut params, days);
    Ok(params)
}

/// Writes `text` to `path`; a private key readable by its owner only.
fn write(path: &Path, text: &str, private: bool) -> Result<()> {
    use std::os::unix::fs::OpenOptionsExt;
    let mode = if private { 0o600 } else { 0o644 };
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(mode)
        .open(path)
        .with_context(|| path.display().to_string())?;
    std::io::Write::write_all(&mut file, text.as_bytes()).with_context(|| path.display().to_string())
}

/// Print the access-control rules a host's router enforces, derived from the graph.
#[derive(clap::Args, Debug)]
pub struct AclArgs {
    /// A pipeline file, or the name of a built-in pipeline.
    pipeline: PathBuf,
    #[arg(long = "set", value_name = "NODE.PARAM=VALUE")]
    overrides: Vec<String>,
    /// The host whose router's rules to print (each host's router has its own).
    #[arg(long)]
    host: String,
    /// The operator's identity, if not read from the pipeline's certificates folder.
    #[arg(long)]
    operator: Option<String>,
    /// Print zenoh's `access_control` section itself.
    #[arg(long)]
    json: bool,
}

impl AclArgs {
    pub fn run(self) -> Result<()> {
        let graph = crate::builtin::load(&self.pipeline, &self.overrides)?;
        if graph.nodes.iter().all(|n| n.host.as_deref() != Some(self.host.as_str())) {
            bail!("no node of {} runs on host {:?}", self.pipeline.display(), self.host);
        }
        let operator = match (&self.operator, &graph.bus.zenoh.tls) {
            (Some(name), _) => Some(name.clone()),
            (None, Some(tls)) => Identities::read(&tls.dir).ok().and_then(|i| i.operator),
            (None, None) => None,
        };
        let rules = graspflow_launch::acl::rules(&graph, &self.host, operator.as_deref());
        if self.json {
            println!("{}", serde_json::to_string_pretty(&rules)?);
        } else {
            print!("{}", table(&rules, &self.host));
        }
        Ok(())
    }
}

/// The rules as one block per identity: who it is, what it may publish and read.
fn table(rules: &serde_json::Value, host: &str) -> String {
    let keys = |rule_id: &str| -> Vec<String> {
        let rule = rules["rules"].as_array().into_iter().flatten().find(|r| r["id"] == rule_id);
        let keys = rule.and_then(|r| r["key_exprs"].as_array()).into_iter().flatten();
        keys.filter_map(|k| k.as_str().map(String::from)).collect()
    };
    let mut out = format!("access control of host {host}'s router (default: deny)\n");
    for subject in rules["subjects"].as_array().into_iter().flatten().filter(|s| s["id"] != "everyone") {
        let id = subject["id"].as_str().unwrap_or_default();
        let who = ["cert_common_names", "zids", "link_protocols"]
            .iter()
            .filter_map(|field| Some(format!("{field} {}", subject.get(*field)?)))
            .collect::<Vec<_>>()
            .join(", ");
        let (publishes, reads) = (keys(&format!("{id}-publishes")), keys(&format!("{id}-subscribes")));
        out.push_str(&format!(
            "{id}  ({who})\n  publishes: {}\n  reads:     {}\n",
            list(&publishes),
            list(&reads)
        ));
        // Latched topics: the launcher's latch answers for them, the nodes that read them ask.
        for (verb, rule) in [("answers:  ", "answers"), ("asks:     ", "asks")] {
            let keys = keys(&format!("{id}-{rule}"));
            if !keys.is_empty() {
                out.push_str(&format!("  {verb} {}\n", list(&keys)));
            }
        }
    }
    out.push_str("everyone: announces and looks up publishers (graspflow-topics/**), learns which topics have readers and answerers\n");
    out
}

fn list(keys: &[String]) -> String {
    if keys.is_empty() {
        "nothing".into()
    } else {
        keys.join(" ")
    }
}
