//! The catalogue of generated items: for each, what it takes, what it returns and
//! what it means. The bridge request and the emitter both read it, so the two cannot
//! disagree about a signature.

/// A group of symbols a generated function takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    /// Coordinates q (method argument `q`).
    Q,
    /// Velocities q' (method argument `qd`).
    Qd,
    /// Generalized control input u (method argument `u`).
    U,
    /// Parameters (the fields of `self`).
    P,
}

impl Input {
    /// The group's name in the bridge protocol, also the method argument's name.
    pub fn group(self) -> &'static str {
        match self {
            Input::Q => "q",
            Input::Qd => "qd",
            Input::U => "u",
            Input::P => "p",
        }
    }
}

/// A size, in terms of the plant's dimensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Size {
    /// n, the number of coordinates.
    N,
    /// m, the number of constraints.
    M,
    /// n − m, the number of free coordinates.
    P,
}

/// One output of a generated function: a column vector or a matrix.
#[derive(Clone, Copy, Debug)]
pub struct Output {
    /// The output's name in the bridge protocol.
    pub name: &'static str,
    /// Its rows.
    pub rows: Size,
    /// Its columns, `None` for a column vector.
    pub cols: Option<Size>,
}

/// A generated method of the plant.
#[derive(Clone, Copy, Debug)]
pub struct Item {
    /// Method name, also the CasADi function's name.
    pub name: &'static str,
    /// The method's doc comment.
    pub doc: &'static str,
    /// What it takes, in order (`P` is always last and comes from `self`).
    pub inputs: &'static [Input],
    /// What it returns.
    pub outputs: &'static [Output],
    /// Whether it belongs to the transformed model (needs `tangent`).
    pub transformed: bool,
}

const fn vector(name: &'static str, rows: Size) -> Output {
    Output {
        name,
        rows,
        cols: None,
    }
}

const fn matrix(name: &'static str, rows: Size, cols: Size) -> Output {
    Output {
        name,
        rows,
        cols: Some(cols),
    }
}

use Input::{P, Q, Qd, U};

/// Every item, in the order it is emitted.
pub const ITEMS: &[Item] = &[
    Item {
        name: "inertia",
        doc: "The inertia matrix M(q), eq. (1).",
        inputs: &[Q, P],
        outputs: &[matrix("M", Size::N, Size::N)],
        transformed: false,
    },
    Item {
        name: "bias",
        doc: "The bias F(q, q'), eq. (1).",
        inputs: &[Q, Qd, P],
        outputs: &[vector("F", Size::N)],
        transformed: false,
    },
    Item {
        name: "constraint",
        doc: "The constraint φ(q), eq. (2).",
        inputs: &[Q, P],
        outputs: &[vector("phi", Size::M)],
        transformed: false,
    },
    Item {
        name: "jacobian",
        doc: "The constraint Jacobian J(q) = ∂φ/∂q.",
        inputs: &[Q, P],
        outputs: &[matrix("J", Size::M, Size::N)],
        transformed: false,
    },
    Item {
        name: "jacobian_dot_qdot",
        doc: "γ = J'(q) q' = ∂(J q')/∂q · q', the velocity term of eq. (4).",
        inputs: &[Q, Qd, P],
        outputs: &[vector("gamma", Size::M)],
        transformed: false,
    },
    Item {
        name: "contact_force",
        doc: "The contact force λ = (J M⁻¹ Jᵀ)⁻¹ (J M⁻¹ (F − u) − J'q'), eq. (5).",
        inputs: &[Q, Qd, U, P],
        outputs: &[vector("lambda", Size::M)],
        transformed: false,
    },
    Item {
        name: "projector",
        doc: "The projector K = I − Jᵀ (J M⁻¹ Jᵀ)⁻¹ J M⁻¹, eq. (6).",
        inputs: &[Q, P],
        outputs: &[matrix("K", Size::N, Size::N)],
        transformed: false,
    },
    Item {
        name: "projector_pinv",
        doc: "The pseudo-inverse K⁺ of eq. (32) in closed form, (I − Jᵀ(JJᵀ)⁻¹J)(I − WJᵀ(JW²Jᵀ)⁻¹JW) with W = M⁻¹.",
        inputs: &[Q, P],
        outputs: &[matrix("K_pinv", Size::N, Size::N)],
        transformed: false,
    },
    Item {
        name: "reduced_bias",
        doc: "The reduced bias H = K F + Jᵀ (J M⁻¹ Jᵀ)⁻¹ J'q' of eq. (6), with M q'' + H = K u (eq. 7).",
        inputs: &[Q, Qd, P],
        outputs: &[vector("H", Size::N)],
        transformed: false,
    },
    Item {
        name: "chart",
        doc: "The free coordinates and their rates (x2, x2') = (X2(q), ∂X2/∂q · q'), eq. (8)-(10).",
        inputs: &[Q, Qd, P],
        outputs: &[vector("x2", Size::P), vector("dx2", Size::P)],
        transformed: true,
    },
    Item {
        name: "transform",
        doc: "The transformation T = (∂X/∂q)⁻¹ for X = [φ; X2], eq. (11).",
        inputs: &[Q, P],
        outputs: &[matrix("T", Size::N, Size::N)],
        transformed: true,
    },
    Item {
        name: "transformed_inertia",
        doc: "The transformed inertia M̄ = Tᵀ M T, eq. (11).",
        inputs: &[Q, P],
        outputs: &[matrix("M_bar", Size::N, Size::N)],
        transformed: true,
    },
    Item {
        name: "transformed_bias",
        doc: "The transformed bias F̄ = Tᵀ (F + M T'x'), eq. (12).",
        inputs: &[Q, Qd, P],
        outputs: &[vector("F_bar", Size::N)],
        transformed: true,
    },
];

/// The items a plant gets: the transformed-model ones only with `tangent`.
pub fn for_plant(has_tangent: bool) -> impl Iterator<Item = &'static Item> {
    ITEMS
        .iter()
        .filter(move |item| has_tangent || !item.transformed)
}
