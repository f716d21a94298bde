//! The choices a pipeline file makes that both of its stages hold, the file as written and the
//! validated graph: what a node's exit does, when it is restarted, and which transport a topic
//! takes. Their own module, so that neither stage imports the other for them.

use graspflow_transport::Backend;
use schemars::JsonSchema;
use serde::Deserialize;
use std::fmt;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum OnExit {
    #[default]
    Continue,
    Shutdown,
}

/// When the launcher starts a node.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Start {
    /// With the others, in pipeline order.
    #[default]
    Now,
    /// Once every other node of its host says it is ready (`Context::ready`: its model loaded,
    /// its ports open); e.g. an experiment driver, which then needs no grace period.
    AfterReady,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RestartPolicy {
    #[default]
    Never,
    OnFailure,
    Always,
}

/// A topic's backend as a pipeline file gives it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum TopicBackend {
    Zenoh,
    Iceoryx2,
    /// iceoryx2 where the graph allows it, else zenoh.
    #[default]
    Auto,
}

impl TopicBackend {
    /// The backend ports get before the whole graph is known; `auto` is settled once it is.
    pub fn provisional(self) -> Backend {
        match self {
            Self::Iceoryx2 => Backend::Iceoryx2,
            Self::Zenoh | Self::Auto => Backend::Zenoh,
        }
    }
}

impl fmt::Display for TopicBackend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Zenoh => "zenoh",
            Self::Iceoryx2 => "iceoryx2",
            Self::Auto => "auto",
        })
    }
}
