//! Access control derived from the validated graph, for one host's router (zenoh's own
//! `access_control`, default deny), when the pipeline turns on mutual TLS (`bus.zenoh.tls`).
//!
//! Who is who:
//! - a node of this host: its zenoh id ([`session_id`]), on the router's loopback TCP listener;
//!   it may publish its outputs and read its inputs, nothing else. zenoh ids are not
//!   authenticated: the host is the trust boundary, and what reaches the loopback listener is on
//!   the host already;
//! - any other session on that listener (taps: `topic echo`, `record`): read-only;
//! - another host of the graph: its certificate's common name over QUIC (mutual TLS 1.3); it may publish what its
//!   nodes publish and read what they read;
//! - the operator (`certs init --operator`): its certificate over QUIC; it reads everything and is
//!   the only identity that may publish the topics the graph takes from outside (`/estop`, so it
//!   alone stops and releases), which is what `topic pub` needs.
//!
//! - the launcher's latch ([`crate::latches`]), by its zenoh id: reads the latched topics and
//!   answers for them on `KEY/@latch`, which the nodes that read them may ask.
//!
//! Every identity may announce and look up publishers (liveliness under `graspflow-topics/`) and
//! learn which topics have readers and answerers.

use crate::graph::Graph;
use crate::latches::latched_here;
use crate::session::{session_id, HOSTS_TOPIC, LATCH_ID, LAUNCHER_ID};
use graspflow_transport::trace::TRACE_TOPIC;
use graspflow_transport::{latch_key, Backend};
use serde_json::{json, Value};
use std::collections::BTreeSet;

/// The `access_control` section of `host`'s router.
pub fn rules(graph: &Graph, host: &str, operator: Option<&str>) -> Value {
    let mut acl = Acl { graph, rules: Vec::new(), subjects: Vec::new(), policies: Vec::new() };
    acl.everyone();
    let latched = latched_here(graph, Some(host));
    for node in graph.nodes.iter().filter(|n| n.host.as_deref() == Some(host)) {
        let ids = (0..=node.restart.max_restarts).map(|k| session_id(&graph.bus.prefix, host, &node.id, k));
        let id = format!("node-{}", node.id);
        let subject = json!({"id": id, "zids": ids.collect::<Vec<_>>(), "link_protocols": ["tcp"]});
        acl.grant(subject, acl.published_by(&[node.id.as_str()]), acl.read_by(&[node.id.as_str()]));
        let reads_latched = latched.iter().filter(|t| graph.topics[**t].subscribers.contains(&node.id));
        acl.asks(&id, reads_latched.map(|t| latch_key(&acl.key(t))).collect());
    }
    if !latched.is_empty() {
        let latch = session_id(&graph.bus.prefix, host, LATCH_ID, 0);
        acl.latch(latch, latched.iter().map(|t| acl.key(t)).collect());
    }
    let launcher = vec![session_id(&graph.bus.prefix, host, LAUNCHER_ID, 0)];
    let hosts_topic = BTreeSet::from([acl.key(HOSTS_TOPIC)]);
    acl.grant(
        json!({"id": "launcher", "zids": launcher, "link_protocols": ["tcp"]}),
        hosts_topic.clone(),
        hosts_topic.clone(),
    );
    acl.grant(json!({"id": "taps", "link_protocols": ["tcp"]}), BTreeSet::new(), BTreeSet::from([acl.all()]));
    for other in other_hosts(graph, host) {
        let ids: Vec<&str> =
            graph.nodes.iter().filter(|n| n.host.as_deref() == Some(other)).map(|n| n.id.as_str()).collect();
        let (mut publishes, mut reads) = (acl.published_by(&ids), acl.read_by(&ids));
        publishes.extend(hosts_topic.iter().cloned());
        reads.extend([acl.key(HOSTS_TOPIC), acl.key(TRACE_TOPIC)]);
        acl.grant(
            json!({"id": format!("host-{other}"), "cert_common_names": [other], "link_protocols": ["quic"]}),
            publishes,
            reads,
        );
    }
    if let Some(operator) = operator {
        let external: BTreeSet<String> = graph
            .topics
            .values()
            .filter(|t| t.publisher.is_none() && t.backend == Backend::Zenoh)
            .map(|t| acl.key(&t.name))
            .collect();
        acl.grant(
            json!({"id": "operator", "cert_common_names": [operator], "link_protocols": ["quic"]}),
            external,
            BTreeSet::from([acl.all()]),
        );
    }
    json!({"enabled": true, "default_permission": "deny", "rules": acl.rules, "subjects": acl.subjects, "policies": acl.policies})
}

/// The hosts other than `host` that nodes of the graph name.
fn other_hosts<'g>(graph: &'g Graph, host: &str) -> BTreeSet<&'g str> {
    graph.nodes.iter().filter_map(|n| n.host.as_deref()).filter(|h| *h != host).collect()
}

struct Acl<'g> {
    graph: &'g Graph,
    rules: Vec<Value>,
    subjects: Vec<Value>,
    policies: Vec<Value>,
}

impl Acl<'_> {
    fn key(&self, topic: &str) -> String {
        graspflow_transport::TopicConfig::new(topic, Backend::Zenoh).address(&self.graph.bus.prefix)
    }

    fn all(&self) -> String {
        self.key("**")
    }

    /// The zenoh keys the nodes `ids` publish on (and their hop trace).
    fn published_by(&self, ids: &[&str]) -> BTreeSet<String> {
        let mut keys: BTreeSet<String> = self
            .graph
            .topics
            .values()
            .filter(|t| {
                t.backend == Backend::Zenoh && t.publisher.as_deref().is_some_and(|p| ids.contains(&p))
            })
            .map(|t| self.key(&t.name))
            .collect();
        if !ids.is_empty() && self.graph.bus.trace {
            keys.insert(self.key(TRACE_TOPIC));
        }
        keys
    }

    /// The zenoh keys the nodes `ids` subscribe to.
    fn read_by(&self, ids: &[&str]) -> BTreeSet<String> {
        self.graph
            .topics
            .values()
            .filter(|t| {
                t.backend == Backend::Zenoh && t.subscribers.iter().any(|s| ids.contains(&s.as_str()))
            })
            .map(|t| self.key(&t.name))
            .collect()
    }

    /// Discovery and learning of readers, for every identity.
    fn everyone(&mut self) {
        let liveliness = ["liveliness_token", "liveliness_query", "declare_liveliness_subscriber"];
        self.rule(
            "discovery",
            &liveliness,
            &["ingress", "egress"],
            BTreeSet::from(["graspflow-topics/**".into()]),
        );
        self.rule(
            "readers",
            &["declare_subscriber", "declare_queryable"],
            &["egress"],
            BTreeSet::from([self.all()]),
        );
        self.subjects.push(json!({"id": "everyone"}));
        self.policies.push(json!({"rules": ["discovery", "readers"], "subjects": ["everyone"]}));
    }

    /// `subject` may publish on `publishes` and read `reads`.
    fn grant(&mut self, subject: Value, publishes: BTreeSet<String>, reads: BTreeSet<String>) {
        let id = subject["id"].as_str().unwrap_or_default().to_string();
        let mut rules = Vec::new();
        if !publishes.is_empty() {
            rules.push(self.rule(&format!("{id}-publishes"), &["put", "delete"], &["ingress"], publishes));
        }
        if !reads.is_empty() {
            rules.push(self.rule(
                &format!("{id}-subscribes"),
                &["declare_subscriber"],
                &["ingress"],
                reads.clone(),
            ));
            rules.push(self.rule(&format!("{id}-receives"), &["put", "delete"], &["egress"], reads));
        }
        self.subjects.push(subject);
        if !rules.is_empty() {
            self.policies.push(json!({"rules": rules, "subjects": [id]}));
        }
    }

    /// The launcher's latch (its zenoh id `zid`): reads the latched `keys` and answers for them.
    fn latch(&mut self, zid: String, keys: BTreeSet<String>) {
        let answers: BTreeSet<String> = keys.iter().map(|k| latch_key(k)).collect();
        let rules = vec![
            self.rule("latch-subscribes", &["declare_subscriber"], &["ingress"], keys.clone()),
            self.rule("latch-receives", &["put", "delete"], &["egress"], keys),
            self.rule("latch-answers", &["declare_queryable", "reply"], &["ingress"], answers.clone()),
            self.rule("latch-asked", &["query"], &["egress"], answers),
        ];
        self.subjects.push(json!({"id": "latch", "zids": [zid], "link_protocols": ["tcp"]}));
        self.policies.push(json!({"rules": rules, "subjects": ["latch"]}));
    }

    /// The subject `id` may ask the latches answering on `answers` (its latched inputs).
    fn asks(&mut self, id: &str, answers: BTreeSet<String>) {
        if answers.is_empty() {
            return;
        }
        let rules = vec![
            self.rule(&format!("{id}-asks"), &["query"], &["ingress"], answers.clone()),
            self.rule(&format!("{id}-hears"), &["reply", "declare_queryable"], &["egress"], answers),
        ];
        self.policies.push(json!({"rules": rules, "subjects": [id]}));
    }

    fn rule(&mut self, id: &str, messages: &[&str], flows: &[&str], keys: BTreeSet<String>) -> String {
        self.rules.push(
            json!({"id": id, "messages": messages, "flows": flows, "permission": "allow", "key_exprs": keys}),
        );
        id.to_string()
    }
}
