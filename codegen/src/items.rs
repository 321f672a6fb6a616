//! The catalogue of generated items: for each, what it takes, what it returns and
//! what it means. The bridge request and the emitter both read it, so the two cannot
//! disagree about a signature.

/// A group of symbols a generated function takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    /// Coordinates q (argument `q`).
    Q,
    /// Velocities q' (argument `qd`).
    Qd,
    /// Generalized control input u (argument `u`).
    U,
    /// Parameters (the fields of `self`).
    P,
    /// Measured contact force λ (argument `lambda`).
    Lambda,
    /// Desired joint position q_d (`reference.position`).
    QDesired,
    /// Desired joint velocity q_d' (`reference.velocity`).
    DqDesired,
    /// Desired joint acceleration q_d'' (`reference.acceleration`).
    DdqDesired,
    /// Desired free coordinates x2d (`reference.position`).
    X2Desired,
    /// Desired x2d' (`reference.velocity`).
    Dx2Desired,
    /// Desired x2d'' (`reference.acceleration`).
    Ddx2Desired,
    /// Desired contact force λ_d (`reference.force`).
    LambdaDesired,
    /// ∫(x2 − x2d) dt (argument `integral`).
    Integral,
    /// Sliding slopes C of Theorem 1 (`gains.c`, n entries).
    JointSlope,
    /// Sliding slopes C of Theorem 2 (`gains.c`, n − m entries).
    Slope,
    /// Boundary layer floor ε1 (`gains.epsilon1`).
    Epsilon1,
    /// Boundary layer growth ε2 (`gains.epsilon2`).
    Epsilon2,
    /// Bounds M̂ of eq. (21) (`gains.m_hat`).
    MHat,
    /// Bounds N̂ of eq. (21) (`gains.n_hat`).
    NHat,
    /// Bounds Ĥ of eq. (21) (`gains.h_hat`).
    HHat,
    /// Bounds Ŵ of eq. (38)-(39) (`gains.w_hat`).
    WHat,
    /// Force gain G_f (`gains.g_f`).
    Gf,
    /// CTC velocity gains G_v (`gains.g_v`).
    Gv,
    /// CTC position gains G_d (`gains.g_d`).
    Gd,
    /// Surface weight ι, 0 proportional, 1 integral (`gains.surface`).
    Surface,
}

/// The shape of an input group.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// A column vector.
    Vector(Size),
    /// A matrix, rows x columns.
    Matrix(Size, Size),
    /// One number.
    Scalar,
    /// The plant's parameters.
    Parameters,
}

/// The method argument an input group is read from, in the order arguments appear.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Argument {
    /// `q: &SVector<R, N>`
    Q,
    /// `qd: &SVector<R, N>`
    Qd,
    /// `u: &SVector<R, N>`
    U,
    /// `lambda: &SVector<R, M>`
    Lambda,
    /// `reference: &ReferenceSample<R, K, M>`
    Reference,
    /// `integral: &SVector<R, P>`
    Integral,
    /// `gains: &...Gains`
    Gains,
    /// `self`
    SelfParameters,
}

impl Input {
    /// Every input group.
    pub const ALL: [Input; 25] = [
        Input::Q,
        Input::Qd,
        Input::U,
        Input::P,
        Input::Lambda,
        Input::QDesired,
        Input::DqDesired,
        Input::DdqDesired,
        Input::X2Desired,
        Input::Dx2Desired,
        Input::Ddx2Desired,
        Input::LambdaDesired,
        Input::Integral,
        Input::JointSlope,
        Input::Slope,
        Input::Epsilon1,
        Input::Epsilon2,
        Input::MHat,
        Input::NHat,
        Input::HHat,
        Input::WHat,
        Input::Gf,
        Input::Gv,
        Input::Gd,
        Input::Surface,
    ];

    /// The group's name in the bridge protocol (docs/BRIDGE.md).
    pub fn group(self) -> &'static str {
        match self {
            Input::Q => "q",
            Input::Qd => "qd",
            Input::U => "u",
            Input::P => "p",
            Input::Lambda => "lambda",
            Input::QDesired => "q_d",
            Input::DqDesired => "dq_d",
            Input::DdqDesired => "ddq_d",
            Input::X2Desired => "x2_d",
            Input::Dx2Desired => "dx2_d",
            Input::Ddx2Desired => "ddx2_d",
            Input::LambdaDesired => "lambda_d",
            Input::Integral => "integral",
            Input::JointSlope => "c_q",
            Input::Slope => "c_x2",
            Input::Epsilon1 => "epsilon1",
            Input::Epsilon2 => "epsilon2",
            Input::MHat => "m_hat",
            Input::NHat => "n_hat",
            Input::HHat => "h_hat",
            Input::WHat => "w_hat",
            Input::Gf => "g_f",
            Input::Gv => "g_v",
            Input::Gd => "g_d",
            Input::Surface => "surface",
        }
    }

    /// The group's shape.
    pub fn shape(self) -> Shape {
        use Size::{M, N, P};
        match self {
            Input::P => Shape::Parameters,
            Input::Q
            | Input::Qd
            | Input::U
            | Input::QDesired
            | Input::DqDesired
            | Input::DdqDesired
            | Input::JointSlope
            | Input::HHat => Shape::Vector(N),
            Input::Lambda | Input::LambdaDesired => Shape::Vector(M),
            Input::X2Desired
            | Input::Dx2Desired
            | Input::Ddx2Desired
            | Input::Integral
            | Input::Slope
            | Input::WHat
            | Input::Gv
            | Input::Gd => Shape::Vector(P),
            Input::MHat | Input::NHat => Shape::Matrix(N, N),
            Input::Gf => Shape::Matrix(M, M),
            Input::Epsilon1 | Input::Epsilon2 | Input::Surface => Shape::Scalar,
        }
    }

    /// The group's (rows, columns) in `spec`: what the bridge makes its symbol.
    pub fn dimensions(self, spec: &crate::spec::PlantSpec) -> (usize, usize) {
        match self.shape() {
            Shape::Vector(rows) => (rows.of(spec), 1),
            Shape::Matrix(rows, cols) => (rows.of(spec), cols.of(spec)),
            Shape::Scalar => (1, 1),
            Shape::Parameters => (spec.parameters.value.len(), 1),
        }
    }

    /// The method argument the group is read from.
    pub fn argument(self) -> Argument {
        match self {
            Input::Q => Argument::Q,
            Input::Qd => Argument::Qd,
            Input::U => Argument::U,
            Input::P => Argument::SelfParameters,
            Input::Lambda => Argument::Lambda,
            Input::QDesired
            | Input::DqDesired
            | Input::DdqDesired
            | Input::X2Desired
            | Input::Dx2Desired
            | Input::Ddx2Desired
            | Input::LambdaDesired => Argument::Reference,
            Input::Integral => Argument::Integral,
            _ => Argument::Gains,
        }
    }

    /// The prefix of the local names of the group's entries (`lambda_1`, `g_f_1_2`), or
    /// the whole name of a scalar; `None` where the entries take declared names
    /// (coordinates, velocities, parameters).
    pub fn local_prefix(self) -> Option<&'static str> {
        match self {
            Input::Q | Input::Qd | Input::P => None,
            Input::JointSlope | Input::Slope => Some("c"),
            other => Some(other.group()),
        }
    }
}

/// The trait a generated item belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trait {
    /// `vsc::Plant`
    Plant,
    /// `vsc::TransformedPlant`
    TransformedPlant,
    /// `vsc::NsVsc`
    NsVsc,
    /// `vsc::TVsc`
    TVsc,
    /// `vsc::Ctc`
    Ctc,
}

impl Trait {
    /// The trait of `vsc` and its sizes after the scalar: `("TVsc", [N, M, P])`.
    pub fn path(self) -> (&'static str, &'static [Size]) {
        match self {
            Trait::Plant => ("Plant", &[Size::N, Size::M]),
            Trait::TransformedPlant => ("TransformedPlant", &[Size::N, Size::M, Size::P]),
            Trait::NsVsc => ("NsVsc", &[Size::N, Size::M]),
            Trait::TVsc => ("TVsc", &[Size::N, Size::M, Size::P]),
            Trait::Ctc => ("Ctc", &[Size::N, Size::M, Size::P]),
        }
    }

    /// Every trait, in the order their impls are emitted.
    pub const ALL: [Trait; 5] = [
        Trait::Plant,
        Trait::TransformedPlant,
        Trait::NsVsc,
        Trait::TVsc,
        Trait::Ctc,
    ];

    /// Whether the trait needs the transformed model (a `tangent`).
    pub fn needs_tangent(self) -> bool {
        self.tangent_guard().is_some()
    }

    /// For a trait that needs `tangent`, the never-implemented trait of
    /// `vsc::__private` that bounds its methods' stand-ins on a plant declared without
    /// one, so that calling them is an error saying to add `tangent`
    /// (`emit::absent`).
    pub fn tangent_guard(self) -> Option<&'static str> {
        match self {
            Trait::Plant | Trait::NsVsc => None,
            Trait::TransformedPlant => Some("TangentForTransformedModel"),
            Trait::TVsc => Some("TangentForTVsc"),
            Trait::Ctc => Some("TangentForCtc"),
        }
    }
}

/// The gains type a law takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Gains {
    /// `vsc::NsVscGains<R, N>`
    NsVsc,
    /// `vsc::TVscGains<R, M, P>`
    TVsc,
    /// `vsc::CtcGains<R, M, P>`
    Ctc,
}

impl Gains {
    /// The gains type of `vsc` and its sizes after the scalar: `("TVscGains", [M, P])`.
    pub fn path(self) -> (&'static str, &'static [Size]) {
        match self {
            Gains::NsVsc => ("NsVscGains", &[Size::N]),
            Gains::TVsc => ("TVscGains", &[Size::M, Size::P]),
            Gains::Ctc => ("CtcGains", &[Size::M, Size::P]),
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

impl Size {
    /// The number this size stands for in `spec`.
    pub fn of(self, spec: &crate::spec::PlantSpec) -> usize {
        match self {
            Size::N => spec.n(),
            Size::M => spec.m(),
            Size::P => spec.p(),
        }
    }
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
    /// The trait it belongs to.
    pub belongs_to: Trait,
    /// The gains it takes, for a control law.
    pub gains: Option<Gains>,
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

use Input::{
    DdqDesired, Ddx2Desired, DqDesired, Dx2Desired, Epsilon1, Epsilon2, Gd, Gf, Gv, HHat, Integral,
    JointSlope, Lambda, LambdaDesired, MHat, NHat, P, Q, QDesired, Qd, Slope, Surface, U, WHat,
    X2Desired,
};

/// Every item, in the order it is emitted.
pub const ITEMS: &[Item] = &[
    Item {
        name: "inertia",
        doc: "The inertia matrix M(q), eq. (1).",
        inputs: &[Q, P],
        outputs: &[matrix("M", Size::N, Size::N)],
        belongs_to: Trait::Plant,
        gains: None,
    },
    Item {
        name: "bias",
        doc: "The bias F(q, q'), eq. (1).",
        inputs: &[Q, Qd, P],
        outputs: &[vector("F", Size::N)],
        belongs_to: Trait::Plant,
        gains: None,
    },
    Item {
        name: "constraint",
        doc: "The constraint φ(q), eq. (2).",
        inputs: &[Q, P],
        outputs: &[vector("phi", Size::M)],
        belongs_to: Trait::Plant,
        gains: None,
    },
    Item {
        name: "jacobian",
        doc: "The constraint Jacobian J(q) = ∂φ/∂q.",
        inputs: &[Q, P],
        outputs: &[matrix("J", Size::M, Size::N)],
        belongs_to: Trait::Plant,
        gains: None,
    },
    Item {
        name: "jacobian_dot_qdot",
        doc: "γ = J'(q) q' = ∂(J q')/∂q · q', the velocity term of eq. (4).",
        inputs: &[Q, Qd, P],
        outputs: &[vector("gamma", Size::M)],
        belongs_to: Trait::Plant,
        gains: None,
    },
    Item {
        name: "contact_force",
        doc: "The contact force λ = (J M⁻¹ Jᵀ)⁻¹ (J M⁻¹ (F − u) − J'q'), eq. (5).",
        inputs: &[Q, Qd, U, P],
        outputs: &[vector("lambda", Size::M)],
        belongs_to: Trait::Plant,
        gains: None,
    },
    Item {
        name: "projector",
        doc: "The projector K = I − Jᵀ (J M⁻¹ Jᵀ)⁻¹ J M⁻¹, eq. (6).",
        inputs: &[Q, P],
        outputs: &[matrix("K", Size::N, Size::N)],
        belongs_to: Trait::Plant,
        gains: None,
    },
    Item {
        name: "projector_pinv",
        doc: "The pseudo-inverse K⁺ of eq. (32) in closed form, P_null(J) · P_null(J M⁻¹): both orthogonal projectors built as I − Q₁Q₁ᵀ from an unrolled Householder QR of Jᵀ and of M⁻¹Jᵀ (docs/MATH.md, \"The closed form of K⁺\").",
        inputs: &[Q, P],
        outputs: &[matrix("K_pinv", Size::N, Size::N)],
        belongs_to: Trait::Plant,
        gains: None,
    },
    Item {
        name: "reduced_bias",
        doc: "The reduced bias H = K F + Jᵀ (J M⁻¹ Jᵀ)⁻¹ J'q' of eq. (6), with M q'' + H = K u (eq. 7).",
        inputs: &[Q, Qd, P],
        outputs: &[vector("H", Size::N)],
        belongs_to: Trait::Plant,
        gains: None,
    },
    Item {
        name: "chart",
        doc: "The free coordinates and their rates (x2, x2') = (X2(q), ∂X2/∂q · q'), eq. (8)-(10).",
        inputs: &[Q, Qd, P],
        outputs: &[vector("x2", Size::P), vector("dx2", Size::P)],
        belongs_to: Trait::TransformedPlant,
        gains: None,
    },
    Item {
        name: "transform",
        doc: "The transformation T = (∂X/∂q)⁻¹ for X = [φ; X2], eq. (11).",
        inputs: &[Q, P],
        outputs: &[matrix("T", Size::N, Size::N)],
        belongs_to: Trait::TransformedPlant,
        gains: None,
    },
    Item {
        name: "transformed_inertia",
        doc: "The transformed inertia M̄ = Tᵀ M T, eq. (11).",
        inputs: &[Q, P],
        outputs: &[matrix("M_bar", Size::N, Size::N)],
        belongs_to: Trait::TransformedPlant,
        gains: None,
    },
    Item {
        name: "transformed_bias",
        doc: "The transformed bias F̄ = Tᵀ (F + M T'x'), eq. (12).",
        inputs: &[Q, Qd, P],
        outputs: &[vector("F_bar", Size::N)],
        belongs_to: Trait::TransformedPlant,
        gains: None,
    },
    Item {
        name: "ns_vsc",
        doc: "Theorem 1: u = K⁺ R with R of eq. (27), the boundary layer of eq. (29)-(30) and K⁺ of eq. (32).",
        inputs: &[
            Q, Qd, QDesired, DqDesired, DdqDesired, JointSlope, Epsilon1, Epsilon2, MHat, NHat,
            HHat, P,
        ],
        outputs: &[vector("u", Size::N)],
        belongs_to: Trait::NsVsc,
        gains: Some(Gains::NsVsc),
    },
    Item {
        name: "t_vsc",
        doc: "Theorem 2 / Corollary 3: u = Dᵀ (Tᵀ u) with Tᵀ u of eq. (35) and u_N of eq. (47) (integral surface) or eq. (66) (proportional surface).",
        inputs: T_VSC_INPUTS,
        outputs: &[vector("u", Size::N)],
        belongs_to: Trait::TVsc,
        gains: Some(Gains::TVsc),
    },
    Item {
        name: "t_vsc_force_sensitivity",
        doc: "B = ∂u/∂λ of `t_vsc` (u = u0 + B λ), for the algebraic loop with the plant.",
        inputs: T_VSC_INPUTS,
        outputs: &[matrix("B", Size::N, Size::M)],
        belongs_to: Trait::TVsc,
        gains: Some(Gains::TVsc),
    },
    Item {
        name: "ctc",
        doc: "McClamroch and Wang's computed torque controller: u = Dᵀ (Tᵀ u) with Tᵀ u of eq. (59).",
        inputs: CTC_INPUTS,
        outputs: &[vector("u", Size::N)],
        belongs_to: Trait::Ctc,
        gains: Some(Gains::Ctc),
    },
    Item {
        name: "ctc_force_sensitivity",
        doc: "B = ∂u/∂λ of `ctc` (u = u0 + B λ), for the algebraic loop with the plant.",
        inputs: CTC_INPUTS,
        outputs: &[matrix("B", Size::N, Size::M)],
        belongs_to: Trait::Ctc,
        gains: Some(Gains::Ctc),
    },
];

const T_VSC_INPUTS: &[Input] = &[
    Q,
    Qd,
    Lambda,
    X2Desired,
    Dx2Desired,
    Ddx2Desired,
    LambdaDesired,
    Integral,
    Slope,
    Epsilon1,
    Epsilon2,
    WHat,
    Gf,
    Surface,
    P,
];

const CTC_INPUTS: &[Input] = &[
    Q,
    Qd,
    Lambda,
    X2Desired,
    Dx2Desired,
    Ddx2Desired,
    LambdaDesired,
    Gv,
    Gd,
    Gf,
    P,
];

/// The items a plant gets: the transformed-model ones only with `tangent`.
pub fn for_plant(has_tangent: bool) -> impl Iterator<Item = &'static Item> {
    ITEMS
        .iter()
        .filter(move |item| has_tangent || !item.belongs_to.needs_tangent())
}

/// Why a declared `name` would collide with a generated local name, if it would: the
/// temporaries `w<k>`, the laws' `taint` and the entries of the law inputs (`u_1`, `lambda_d_2`,
/// `m_hat_1_2`, `epsilon1`, ...).
pub fn reserved(name: &str) -> Option<String> {
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if name.strip_prefix('w').is_some_and(digits) {
        return Some("temporaries are named w<k>".to_string());
    }
    if name == "taint" {
        return Some(
            "the control laws bind `taint`, which carries a non-finite input to their result"
                .to_string(),
        );
    }
    if name == "frames" {
        return Some(
            "the raw model of a URDF plant binds its links' frames as `frames`".to_string(),
        );
    }
    Input::ALL.into_iter().find_map(|group| {
        let prefix = group.local_prefix()?;
        let matches = match group.shape() {
            Shape::Scalar => name == prefix,
            _ => name
                .strip_prefix(prefix)
                .and_then(|rest| rest.strip_prefix('_'))
                .is_some_and(|rest| rest.split('_').all(digits) && rest.split('_').count() <= 2),
        };
        matches.then(|| match group.shape() {
            Shape::Scalar => format!("`{prefix}` is an input of the control laws"),
            _ => format!(
                "the entries of the law input `{}` are named {prefix}_<k>",
                group.group()
            ),
        })
    })
}

#[cfg(test)]
mod tests {
    use super::reserved;

    #[test]
    fn the_laws_taint_is_reserved_and_names_like_it_are_not() {
        let why = reserved("taint").expect("`taint` is bound by every control law");
        assert!(why.contains("control laws bind `taint`"), "{why}");
        for free in ["taints", "taint_1", "w_taint"] {
            assert_eq!(reserved(free), None, "{free}");
        }
    }
}
