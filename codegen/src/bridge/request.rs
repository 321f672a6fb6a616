//! The request the bridge script reads: the validated spec as JSON (docs/BRIDGE.md).

use std::collections::HashMap;

use serde::ser::{Serialize, SerializeMap, Serializer};
use serde_json::{Value, json};

use crate::items::Item;
use crate::spec::{BinaryOp, Dynamics, Entry, Expr, Joint, PlantSpec};

/// Protocol version, bumped on any incompatible change of docs/BRIDGE.md.
const PROTOCOL: u32 = 4;

/// The request for deriving some items of a plant, serialized by [`Serialize`] into
/// the JSON of docs/BRIDGE.md. Its text is also the cache key's main ingredient, so it
/// is serialized deterministically (fields in a fixed order, serde_json's maps
/// sorted).
///
/// Every expression is a node of one table, `nodes`, each distinct subexpression once:
/// a declaration that writes `(q2 + q3).cos()` in every entry of M sends and converts
/// it once, and the bridge builds one CasADi graph for the whole plant.
#[derive(serde::Serialize)]
pub struct Request {
    /// Whether to return CasADi's own C code too (`benches/casadi-c`).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub c_source: bool,
    constraint: Vec<u32>,
    coordinates: Vec<String>,
    /// The interval of each coordinate the model checks sample, sent only when the
    /// declaration has a `domain` (so the other plants' cache keys stay as they were).
    #[serde(skip_serializing_if = "Option::is_none")]
    domain: Option<Vec<[f64; 2]>>,
    dynamics: Value,
    functions: Vec<Value>,
    name: String,
    nodes: Vec<Node>,
    parameters: Vec<Value>,
    protocol: u32,
    tangent: Option<Vec<u32>>,
    velocities: Vec<String>,
}

/// The request for deriving `items` of `spec`.
pub fn request(spec: &PlantSpec, items: &[&Item]) -> Request {
    let names = |list: &[proc_macro2::Ident]| list.iter().map(ToString::to_string).collect();
    let mut nodes = Nodes::default();
    let dynamics = dynamics(spec, &mut nodes);
    let constraint = nodes.entries(&spec.constraint.value);
    let tangent = spec.tangent.as_ref().map(|t| nodes.entries(&t.value));
    Request {
        c_source: false,
        constraint,
        coordinates: names(&spec.coordinates.value),
        domain: (!spec.domain.value.is_empty()).then(|| spec.intervals()),
        dynamics,
        functions: items.iter().map(|item| function(spec, item)).collect(),
        name: spec.name.to_string(),
        nodes: nodes.list,
        parameters: spec
            .parameters
            .value
            .iter()
            .map(|p| json!({"name": p.name.to_string(), "nominal": p.nominal}))
            .collect(),
        protocol: PROTOCOL,
        tangent,
        velocities: names(&spec.velocities.value),
    }
}

/// The dynamics as declared: `{"inertia", "bias"}`, `{"kinetic", "potential",
/// "forces"}` or `{"robot", "gravity", "forces"}` (docs/BRIDGE.md), expressions as
/// node indices.
fn dynamics(spec: &PlantSpec, nodes: &mut Nodes) -> Value {
    match &spec.dynamics {
        Dynamics::Matrices { inertia, bias } => {
            let rows: Vec<Vec<u32>> = inertia.value.iter().map(|row| nodes.entries(row)).collect();
            json!({"inertia": rows, "bias": nodes.entries(&bias.value)})
        }
        Dynamics::Energies {
            kinetic,
            potential,
            forces,
        } => json!({
            "kinetic": nodes.intern(&kinetic.value.expr),
            "potential": nodes.intern(&potential.value.expr),
            "forces": forces.as_ref().map(|f| nodes.entries(&f.value)),
        }),
        Dynamics::Robot {
            robot,
            gravity,
            forces,
        } => json!({
            "robot": robot.value.bodies.iter().enumerate().map(|(index, body)| json!({
                "name": body.name,
                "parent": body.parent,
                "joint": match body.joint {
                    Joint::Fixed => json!({"type": "fixed"}),
                    Joint::Revolute(k) => json!({"type": "revolute", "coordinate": k}),
                    Joint::Prismatic(k) => json!({"type": "prismatic", "coordinate": k}),
                },
                "rotation": body.origin.rotation,
                "translation": body.origin.translation,
                "axis": body.axis,
                "mass": body.inertial.map(|_| robot.value.mass_parameter(index)),
                "com": body.inertial.map_or([0.0; 3], |i| i.com),
                "inertia": body.inertial.map_or([[0.0; 3]; 3], |i| i.inertia),
            })).collect::<Vec<_>>(),
            "gravity": gravity,
            "forces": forces.as_ref().map(|f| nodes.entries(&f.value)),
        }),
    }
}

/// One requested function, from its catalogue row: its name, and its inputs and
/// outputs with their shapes, which the bridge builds its symbols from and checks its
/// results against (docs/BRIDGE.md).
fn function(spec: &PlantSpec, item: &Item) -> Value {
    let inputs: Vec<Value> = item
        .inputs
        .iter()
        .map(|input| {
            let (rows, cols) = input.dimensions(spec);
            json!({"group": input.group(), "rows": rows, "cols": cols})
        })
        .collect();
    let outputs: Vec<Value> = item
        .outputs
        .iter()
        .map(|output| {
            json!({
                "name": output.name,
                "rows": output.rows.of(spec),
                "cols": output.cols.map_or(1, |cols| cols.of(spec)),
            })
        })
        .collect();
    json!({"name": item.name, "inputs": inputs, "outputs": outputs})
}

/// The expression table: each distinct node once, every node after its arguments.
#[derive(Default)]
struct Nodes {
    list: Vec<Node>,
    index: HashMap<Node, u32>,
}

impl Nodes {
    /// The node indices of a field's entries.
    fn entries(&mut self, list: &[Entry]) -> Vec<u32> {
        list.iter().map(|e| self.intern(&e.expr)).collect()
    }

    /// The index of `e`'s node, adding it (and its arguments) if it is new.
    fn intern(&mut self, e: &Expr) -> u32 {
        let mut args = |args: &[&Expr]| args.iter().map(|a| self.intern(a)).collect::<Vec<_>>();
        let node = match e {
            Expr::Literal(v) => Node::Literal(v.to_bits()),
            Expr::Name(name) => Node::Variable(name.to_string()),
            // `link.x`: a name no declaration can use, bound by the bridge to the frame.
            Expr::Frame(link, component) => Node::Variable(format!("{link}.{}", component.name())),
            Expr::Neg(a) => Node::Operation("neg", args(&[a]), Extra::None),
            Expr::Binary(op, a, b) => {
                let name = match op {
                    BinaryOp::Add => "add",
                    BinaryOp::Sub => "sub",
                    BinaryOp::Mul => "mul",
                    BinaryOp::Div => "div",
                };
                Node::Operation(name, args(&[a, b]), Extra::None)
            }
            Expr::Powi(a, n) => Node::Operation("powi", args(&[a]), Extra::Exponent(*n)),
            Expr::Powf(a, b) => Node::Operation("powf", args(&[a, b]), Extra::None),
            Expr::Call(function, list) => {
                let list: Vec<&Expr> = list.iter().collect();
                Node::Operation("call", args(&list), Extra::Casadi(function.casadi))
            }
        };
        if let Some(&index) = self.index.get(&node) {
            return index;
        }
        let index = u32::try_from(self.list.len()).expect("fewer than 2^32 expression nodes");
        self.list.push(node.clone());
        self.index.insert(node, index);
        index
    }
}

/// One NODE of docs/BRIDGE.md: a literal (by its bits, so that −0.0 and 0.0 stay
/// apart), a variable, or an operation on earlier nodes.
#[derive(Clone, PartialEq, Eq, Hash)]
enum Node {
    Literal(u64),
    Variable(String),
    Operation(&'static str, Vec<u32>, Extra),
}

/// The entry an operation has besides `op` and `args`.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Extra {
    None,
    /// `powi`'s `n`.
    Exponent(i32),
    /// A call's `casadi` function name.
    Casadi(&'static str),
}

impl Serialize for Node {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(None)?;
        match self {
            Node::Literal(bits) => map.serialize_entry("lit", &f64::from_bits(*bits))?,
            Node::Variable(name) => map.serialize_entry("var", name)?,
            Node::Operation(op, args, extra) => {
                map.serialize_entry("args", args)?;
                match extra {
                    Extra::None => {}
                    Extra::Exponent(n) => map.serialize_entry("n", n)?,
                    Extra::Casadi(name) => map.serialize_entry("casadi", name)?,
                }
                map.serialize_entry("op", op)?;
            }
        }
        map.end()
    }
}

#[cfg(test)]
mod tests {
    use serde_json::{Value, json};

    /// The request of a declaration, as the script reads it.
    fn request_json(tokens: proc_macro2::TokenStream) -> Value {
        let spec = crate::parse(tokens).unwrap();
        let items: Vec<_> = crate::items::for_plant(spec.tangent.is_some()).collect();
        serde_json::to_value(super::request(&spec, &items)).unwrap()
    }

    #[test]
    fn each_distinct_subexpression_is_one_node_after_its_arguments() {
        let request = request_json(quote::quote! {
            pub struct P {
                coordinates: [x, y],
                velocities: [dx, dy],
                parameters: { m: 1.0 },
                inertia: [[m * (x + y).cos() + 2.0, m * (x + y).cos()], [m * (x + y).cos(), m]],
                bias: [0.0, 0.0],
                constraint: [y - (x + y).cos()],
            }
        });
        let nodes = request["nodes"].as_array().unwrap();
        let index = |node: Value| {
            let found: Vec<_> = (0..nodes.len()).filter(|&k| nodes[k] == node).collect();
            assert_eq!(
                found.len(),
                1,
                "{node} is in the table {} times",
                found.len()
            );
            json!(found[0])
        };
        let (x, y, m) = (
            index(json!({"var": "x"})),
            index(json!({"var": "y"})),
            index(json!({"var": "m"})),
        );
        let sum = index(json!({"op": "add", "args": [x, y]}));
        let cos = index(json!({"op": "call", "casadi": "cos", "args": [sum]}));
        let product = index(json!({"op": "mul", "args": [m, cos]}));
        let inertia = &request["dynamics"]["inertia"];
        assert_eq!(inertia[0][1], product);
        assert_eq!(inertia[1][0], product);
        assert_eq!(
            request["constraint"][0],
            index(json!({"op": "sub", "args": [y, cos]}))
        );
        let zero = index(json!({"lit": 0.0}));
        assert_eq!(request["dynamics"]["bias"], json!([zero, zero]));
        for (k, node) in nodes.iter().enumerate() {
            for arg in node["args"].as_array().into_iter().flatten() {
                assert!(
                    arg.as_u64().unwrap() < k as u64,
                    "node {k} uses a later node"
                );
            }
        }
    }
}
