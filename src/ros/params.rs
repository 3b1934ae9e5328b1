//! The node's parameters: every config value, the body's actuators and joints, and `fast`,
//! the one a running node lets `ros2 param set` change. Their six `rcl_interfaces` services
//! (`~/list_parameters`, `~/get_parameters`, `~/get_parameter_types`, `~/set_parameters`,
//! `~/set_parameters_atomically`, `~/describe_parameters`) are served here rather than by
//! ros2-client, whose descriptors call every parameter writable and undescribed: here
//! `ros2 param describe` shows the read-only flag the set rules enforce, and what each one is.

use super::{ros, RosError};
use crate::config::Config;
use crate::model::Model;
use futures::{FutureExt, StreamExt};
use ros2_client::dds::{Node, Server};
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces as rcl;
use ros2_client::{Name, NodeOptions, ParameterValue, ServiceTypeName};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Whether the loop runs unpaced, as the node's `fast` parameter says; the parameter is the one
/// a running node lets `ros2 param set` change (never while it drives a robot, which lives in
/// real time).
#[derive(Clone, Debug)]
pub struct FastSwitch {
    pub(super) fast: Arc<AtomicBool>,
    pub(super) locked: bool,
}

impl FastSwitch {
    /// Starting `fast` (unpaced) or not; `locked` refuses changes.
    pub fn new(fast: bool, locked: bool) -> Self {
        FastSwitch {
            fast: Arc::new(AtomicBool::new(fast)),
            locked,
        }
    }

    /// True while the loop should run unpaced.
    pub fn fast(&self) -> bool {
        self.fast.load(Ordering::Relaxed)
    }
}

/// Which parameters may change once the node runs, and what each one is. The set services
/// and the descriptors both ask here, so `describe` cannot disagree with `set`.
#[derive(Clone, Debug)]
pub(super) struct Rules {
    /// `fast` is locked too (the node drives a robot).
    fast_locked: bool,
    /// Description of each declared parameter.
    descriptions: BTreeMap<String, String>,
}

impl Rules {
    /// Whether `name` is read-only on the running node.
    pub(super) fn read_only(&self, name: &str) -> bool {
        name != "fast" || self.fast_locked
    }

    /// Whether `name` may take `value` on the running node; the reason if not.
    fn check(&self, name: &str, value: &ParameterValue) -> Result<(), String> {
        if name == "fast" {
            return match value {
                _ if self.fast_locked => Err(
                    "`fast` cannot change while the node drives a robot: a robot lives in real time".into(),
                ),
                ParameterValue::Boolean(_) => Ok(()),
                other => Err(format!("`fast` is a boolean, got {other:?}")),
            };
        }
        Err(format!(
            "`{name}` is read when the node starts: put it in the parameters file and restart"
        ))
    }

    /// Whether a set of `p` on `node` may go ahead: declared, of the same type, and allowed
    /// by [`Self::check`]; the reason if not.
    fn allows(&self, node: &Node, p: &ros2_client::Parameter) -> Result<(), String> {
        match node.get_parameter(&p.name) {
            None => Err(format!(
                "no parameter '{}' on this node (`ros2 param list` lists them)",
                p.name
            )),
            Some(old) if std::mem::discriminant(&old) != std::mem::discriminant(&p.value) => {
                Err(format!(
                    "parameter '{}' is {:?}, not {:?}: a parameter keeps its type",
                    p.name,
                    old.to_parameter_type(),
                    p.value.to_parameter_type()
                ))
            }
            Some(_) => self.check(&p.name, &p.value),
        }
    }

    /// The descriptor `ros2 param describe` shows for `name`, whose value is `value`.
    fn describe(&self, name: &str, value: &ParameterValue) -> raw::ParameterDescriptor {
        let read_only = self.read_only(name);
        raw::ParameterDescriptor {
            name: name.into(),
            r#type: ParameterValue::to_parameter_type_raw(value),
            description: self.descriptions.get(name).cloned().unwrap_or_default(),
            additional_constraints: if read_only {
                "read at start-up: set it in the parameters file".into()
            } else {
                String::new()
            },
            read_only,
            dynamic_typing: false,
            floating_point_range: Vec::new(),
            integer_range: Vec::new(),
        }
    }
}

/// What a config value under `name` (`section.key`) is, for its descriptor.
fn config_description(name: &str) -> String {
    let section = name.split('.').next().unwrap_or(name);
    format!("configuration `{name}` (section `{section}` of the config file)")
}

/// `options` with every parameter declared, and the rules their sets follow; `fast` carries
/// the `fast` parameter to the loop.
pub(super) fn declare(
    options: NodeOptions,
    config: &Config,
    model: &Model,
    fast: &FastSwitch,
) -> (NodeOptions, Rules) {
    // Every config value, flattened to `section.key` as ros2 param shows nested YAML.
    let mut value = serde_json::to_value(config).expect("configs serialise");
    // Training settings do not affect playback.
    if let Some(m) = value.as_object_mut() {
        m.remove("train");
    }
    let mut flat = Vec::new();
    flatten("", &value, &mut flat);
    let mut declared: Vec<(String, ParameterValue, String)> = flat
        .into_iter()
        .map(|(name, v)| {
            let about = config_description(&name);
            (name, v, about)
        })
        .collect();
    // The body's actuators, from its description.
    declared.push((
        "body.name".into(),
        ParameterValue::String(model.name.clone()),
        "the body this node drives".into(),
    ));
    for (class, pd) in model.gains() {
        for (key, v, what) in [
            ("kp", pd.kp, "PD stiffness (N m/rad)"),
            ("kd", pd.kd, "PD damping (N m s/rad)"),
            ("max_torque", pd.max_torque, "torque limit (N m)"),
        ] {
            declared.push((
                format!("body.pd.{}.{key}", class.key()),
                ParameterValue::Double(v),
                format!("{what} of the body's {} joints", class.key()),
            ));
        }
    }
    declared.push((
        "joints".into(),
        ParameterValue::StringArray(model.dof_names()),
        "the actuated joints, in the order of ~/commands".into(),
    ));
    declared.push((
        "fast".into(),
        ParameterValue::Boolean(fast.fast()),
        "run the loop as fast as the CPU allows, not in real time (never on a robot)".into(),
    ));
    let mut descriptions = BTreeMap::new();
    descriptions.insert(
        "use_sim_time".to_string(),
        "take time from /clock (signbot keeps its own clock)".to_string(),
    );
    let mut options = options;
    for (name, v, about) in declared {
        options = options.declare_parameter(&name, v);
        descriptions.insert(name, about);
    }
    let rules = Rules {
        fast_locked: fast.locked,
        descriptions,
    };
    let setter = fast.fast.clone();
    let options = options.parameter_set_action(Box::new(move |name, value| {
        if let ("fast", ParameterValue::Boolean(b)) = (name, value) {
            setter.store(*b, Ordering::Relaxed);
            tracing::info!("parameter fast = {b}");
        }
        Ok(())
    }));
    (options, rules)
}

fn flatten(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, ParameterValue)>) {
    use serde_json::Value as J;
    let key = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        J::Object(m) => {
            for (k, x) in m {
                flatten(&key(k), x, out);
            }
        }
        J::Bool(b) => out.push((prefix.into(), ParameterValue::Boolean(*b))),
        J::Number(n) if n.is_i64() || n.is_u64() => out.push((
            prefix.into(),
            ParameterValue::Integer(n.as_i64().unwrap_or(i64::MAX)),
        )),
        J::Number(n) => out.push((
            prefix.into(),
            ParameterValue::Double(n.as_f64().unwrap_or(0.0)),
        )),
        J::String(s) => out.push((prefix.into(), ParameterValue::String(s.clone()))),
        J::Array(a) if a.iter().all(|x| x.is_string()) => out.push((
            prefix.into(),
            ParameterValue::StringArray(
                a.iter()
                    .filter_map(|x| x.as_str().map(String::from))
                    .collect(),
            ),
        )),
        J::Array(a) if !a.is_empty() && a.iter().all(|x| x.is_number()) => out.push((
            prefix.into(),
            ParameterValue::DoubleArray(a.iter().filter_map(|x| x.as_f64()).collect()),
        )),
        _ => {}
    }
}

/// What `~/list_parameters` answers for `prefixes` and `depth` over `names`, as rclcpp does:
/// no prefixes lists every name of at most `depth` dot-separated parts (0: any); a prefix
/// lists itself and the names under it down to `depth` more parts. `prefixes` of the answer
/// are the namespaces (all but the last part) of the names listed.
fn list(names: &[String], prefixes: &[String], depth: u64) -> rcl::ListParametersResult {
    let shallow = |rest: &str| depth == 0 || (rest.matches('.').count() as u64) < depth;
    let mut out = rcl::ListParametersResult {
        names: Vec::new(),
        prefixes: Vec::new(),
    };
    for name in names {
        let listed = if prefixes.is_empty() {
            shallow(name)
        } else {
            prefixes.iter().any(|p| {
                name == p
                    || name
                        .strip_prefix(p.as_str())
                        .and_then(|rest| rest.strip_prefix('.'))
                        .is_some_and(shallow)
            })
        };
        if !listed {
            continue;
        }
        out.names.push(name.clone());
        if let Some((ns, _)) = name.rsplit_once('.') {
            if !out.prefixes.iter().any(|p| p == ns) {
                out.prefixes.push(ns.to_string());
            }
        }
    }
    out
}

/// The node's parameter services and the rules they apply.
pub(super) struct Parameters {
    pub(super) servers: ParamServers,
    pub(super) rules: Rules,
}

impl Parameters {
    /// Answers requests until `stop` resolves.
    pub(super) async fn serve(self, node: &Node, stop: futures::channel::oneshot::Receiver<()>) {
        self.servers.serve(node, &self.rules, stop).await
    }
}

/// The six parameter services, created with the node's other entities and served by
/// [`Parameters::serve`] once the node is built.
pub(super) struct ParamServers {
    list: Server<rcl::ListParametersRequest, rcl::ListParametersResponse>,
    get: Server<rcl::GetParametersRequest, rcl::GetParametersResponse>,
    types: Server<rcl::GetParameterTypesRequest, rcl::GetParameterTypesResponse>,
    set: Server<rcl::SetParametersRequest, rcl::SetParametersResponse>,
    atomic: Server<rcl::SetParametersRequest, rcl::SetParametersAtomicallyResponse>,
    describe: Server<rcl::DescribeParametersRequest, rcl::DescribeParametersResponse>,
}

impl ParamServers {
    /// The services under the node's name, as rclcpp names and types them (enhanced
    /// mapping, as ros2-client's own parameter services use).
    pub(super) fn create(node: &mut Node, node_name: &str) -> Result<Self, RosError> {
        fn one<Q, A>(node: &mut Node, ns: &str, service: &str) -> Result<Server<Q, A>, RosError>
        where
            Q: ros2_client::Message + Clone + 'static,
            A: ros2_client::Message + Clone + 'static,
        {
            // The type's name is the service's in CamelCase: get_parameters -> GetParameters.
            let ty: String = service
                .split('_')
                .map(|w| {
                    let mut c = w.chars();
                    c.next()
                        .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                        .unwrap_or_default()
                })
                .collect();
            let qos = super::service_qos();
            node.create_server(
                ros2_client::ServiceMapping::Enhanced,
                &Name::new(ns, service).map_err(ros("parameter service name"))?,
                &ServiceTypeName::new("rcl_interfaces", &ty),
                qos.clone(),
                qos,
            )
            .map_err(ros("creating a parameter service"))
        }
        let ns = format!("/{node_name}");
        Ok(ParamServers {
            list: one(node, &ns, "list_parameters")?,
            get: one(node, &ns, "get_parameters")?,
            types: one(node, &ns, "get_parameter_types")?,
            set: one(node, &ns, "set_parameters")?,
            atomic: one(node, &ns, "set_parameters_atomically")?,
            describe: one(node, &ns, "describe_parameters")?,
        })
    }

    /// Answers requests until `stop` resolves. Values live in `node` (whose sets publish
    /// `/parameter_events`); `rules` say which sets go ahead.
    pub(super) async fn serve(
        self,
        node: &Node,
        rules: &Rules,
        stop: futures::channel::oneshot::Receiver<()>,
    ) {
        let value = |name: &str| node.get_parameter(name).unwrap_or(ParameterValue::NotSet);
        let set_one = |p: raw::Parameter| -> raw::SetParametersResult {
            let p = ros2_client::Parameter::from(p);
            rules
                .allows(node, &p)
                .and_then(|()| node.set_parameter(&p.name, p.value))
                .into()
        };
        let list = answer(&self.list, "list_parameters", |q| {
            rcl::ListParametersResponse {
                result: list(&node.list_parameters(), &q.prefixes, q.depth),
            }
        });
        let get = answer(&self.get, "get_parameters", |q| {
            rcl::GetParametersResponse {
                values: q.names.iter().map(|n| value(n).into()).collect(),
            }
        });
        let types = answer(&self.types, "get_parameter_types", |q| {
            rcl::GetParameterTypesResponse {
                values: q
                    .names
                    .iter()
                    .map(|n| ParameterValue::to_parameter_type_raw(&value(n)))
                    .collect(),
            }
        });
        let set = answer(&self.set, "set_parameters", |q| {
            rcl::SetParametersResponse {
                results: q.parameter.into_iter().map(set_one).collect(),
            }
        });
        let atomic = answer(&self.atomic, "set_parameters_atomically", |q| {
            // All or nothing: every change is checked before any is made.
            let params: Vec<ros2_client::Parameter> =
                q.parameter.into_iter().map(Into::into).collect();
            let refused = params.iter().find_map(|p| rules.allows(node, p).err());
            let result = match refused {
                Some(why) => Err(why),
                None => params
                    .into_iter()
                    .try_for_each(|p| node.set_parameter(&p.name, p.value)),
            };
            rcl::SetParametersAtomicallyResponse {
                result: result.into(),
            }
        });
        let describe = answer(&self.describe, "describe_parameters", |q| {
            rcl::DescribeParametersResponse {
                values: q
                    .names
                    .iter()
                    .map(|n| rules.describe(n, &value(n)))
                    .collect(),
            }
        });
        let all = futures::future::join(
            futures::future::join3(list, get, types),
            futures::future::join3(set, atomic, describe),
        );
        futures::future::select(Box::pin(all), stop.fuse()).await;
    }
}

/// Answers each request at `server` with `reply`, until its stream ends.
async fn answer<Q, A>(server: &Server<Q, A>, what: &str, reply: impl Fn(Q) -> A)
where
    Q: ros2_client::Message + 'static,
    A: ros2_client::Message + 'static,
{
    let mut requests = server.receive_request_stream();
    while let Some(r) = requests.next().await {
        match r {
            Ok((id, q)) => {
                if let Err(e) = server.async_send_response(id, reply(q)).await {
                    tracing::warn!("answering ~/{what}: {e:?}");
                }
            }
            Err(e) => tracing::warn!("dropped a malformed ~/{what} request: {e:?}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn lists_as_rclcpp_does() {
        let all = names(&["fast", "sim.dt", "sim.physics_hz", "body.pd.hand.kp"]);
        let l = list(&all, &[], 0);
        assert_eq!(l.names, all);
        assert_eq!(l.prefixes, names(&["sim", "body.pd.hand"]));
        assert_eq!(list(&all, &[], 1).names, names(&["fast"]));
        assert_eq!(
            list(&all, &[], 2).names,
            names(&["fast", "sim.dt", "sim.physics_hz"])
        );
        assert_eq!(
            list(&all, &names(&["sim"]), 0).names,
            names(&["sim.dt", "sim.physics_hz"])
        );
        assert!(list(&all, &names(&["body"]), 1).names.is_empty());
        assert_eq!(
            list(&all, &names(&["body"]), 3).names,
            names(&["body.pd.hand.kp"])
        );
        // A prefix is a whole part: `si` is not `sim`.
        assert!(list(&all, &names(&["si"]), 0).names.is_empty());
    }

    fn rules(fast_locked: bool) -> Rules {
        Rules {
            fast_locked,
            descriptions: BTreeMap::new(),
        }
    }

    #[test]
    fn descriptors_say_what_sets_allow() {
        let (b, d) = (ParameterValue::Boolean(true), ParameterValue::Double(1.0));
        for locked in [false, true] {
            let r = rules(locked);
            for (name, v) in [("fast", &b), ("sim.physics_hz", &d), ("use_sim_time", &b)] {
                assert_eq!(
                    r.describe(name, v).read_only,
                    r.check(name, v).is_err(),
                    "{name}, locked {locked}"
                );
            }
        }
        assert!(rules(false)
            .check("fast", &ParameterValue::Integer(1))
            .unwrap_err()
            .contains("boolean"));
    }
}
