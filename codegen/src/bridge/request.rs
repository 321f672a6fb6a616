//! The request the bridge script reads: the validated spec as JSON (docs/BRIDGE.md).

use serde_json::{Value, json};

use crate::items::Item;
use crate::spec::{BinaryOp, Entry, Expr, PlantSpec};

/// Protocol version, bumped on any incompatible change of docs/BRIDGE.md.
const PROTOCOL: u32 = 2;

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
        "inertia": spec.inertia.value.iter().map(|row| entries(row)).collect::<Vec<_>>(),
        "bias": entries(&spec.bias.value),
        "constraint": entries(&spec.constraint.value),
        "tangent": spec.tangent.as_ref().map(|t| entries(&t.value)),
        "functions": items.iter().map(|item| function(spec, item)).collect::<Vec<_>>(),
    })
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
