//! The request the bridge script reads: the validated spec as JSON (docs/BRIDGE.md).

use serde_json::{Value, json};

use crate::items::Item;
use crate::spec::{BinaryOp, Dynamics, Entry, Expr, Joint, PlantSpec};

/// Protocol version, bumped on any incompatible change of docs/BRIDGE.md.
const PROTOCOL: u32 = 3;

/// The JSON request for deriving `items` of `spec`. Its text is also the cache key's
/// main ingredient, so it is serialized deterministically (serde_json's maps are
/// sorted).
pub fn request(spec: &PlantSpec, items: &[&Item]) -> Value {
    let entries = |list: &[Entry]| list.iter().map(|e| expr(&e.expr)).collect::<Vec<_>>();
    json!({
        "protocol": PROTOCOL,
        "name": spec.name.to_string(),
        "coordinates": spec.coordinates.value.iter().map(ToString::to_string).collect::<Vec<_>>(),
        "velocities": spec.velocities.value.iter().map(ToString::to_string).collect::<Vec<_>>(),
        "parameters": spec.parameters.value.iter()
            .map(|p| json!({"name": p.name.to_string(), "nominal": p.nominal}))
            .collect::<Vec<_>>(),
        "dynamics": dynamics(spec),
        "constraint": entries(&spec.constraint.value),
        "tangent": spec.tangent.as_ref().map(|t| entries(&t.value)),
        "functions": items.iter().map(|item| function(spec, item)).collect::<Vec<_>>(),
    })
}

/// The dynamics as declared: `{"inertia", "bias"}` or `{"kinetic", "potential",
/// "forces"}` (docs/BRIDGE.md).
fn dynamics(spec: &PlantSpec) -> Value {
    let entries = |list: &[Entry]| list.iter().map(|e| expr(&e.expr)).collect::<Vec<_>>();
    match &spec.dynamics {
        Dynamics::Matrices { inertia, bias } => json!({
            "inertia": inertia.value.iter().map(|row| entries(row)).collect::<Vec<_>>(),
            "bias": entries(&bias.value),
        }),
        Dynamics::Energies {
            kinetic,
            potential,
            forces,
        } => json!({
            "kinetic": expr(&kinetic.value.expr),
            "potential": expr(&potential.value.expr),
            "forces": forces.as_ref().map(|f| entries(&f.value)),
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
            "forces": forces.as_ref().map(|f| entries(&f.value)),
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

fn expr(e: &Expr) -> Value {
    let op = |name: &str, args: &[&Expr]| json!({"op": name, "args": args.iter().map(|a| expr(a)).collect::<Vec<_>>()});
    match e {
        Expr::Literal(v) => json!({ "lit": v }),
        Expr::Name(name) => json!({ "var": name.to_string() }),
        // `link.x`: a name no declaration can use, bound by the bridge to the frame.
        Expr::Frame(link, component) => json!({ "var": format!("{link}.{}", component.name()) }),
        Expr::Neg(a) => op("neg", &[a]),
        Expr::Binary(bin, a, b) => {
            let name = match bin {
                BinaryOp::Add => "add",
                BinaryOp::Sub => "sub",
                BinaryOp::Mul => "mul",
                BinaryOp::Div => "div",
            };
            op(name, &[a, b])
        }
        Expr::Powi(a, n) => json!({"op": "powi", "args": [expr(a)], "n": n}),
        Expr::Powf(a, b) => op("powf", &[a, b]),
        Expr::Call(function, args) => json!({
            "op": "call",
            "casadi": function.casadi,
            "args": args.iter().map(expr).collect::<Vec<_>>(),
        }),
    }
}
