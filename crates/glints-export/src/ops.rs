//! Static operation counts of the method library (`glints methods --ops`, docs/integration.md
//! "Operation counts"): per method, the operations of `<id>_prepare` (once per pixel) and
//! `<id>_eval` (once per pixel and light), read from naga's IR of the method's module
//! (common files + method + adapter, as the renderer composes it).
//!
//! How it counts (a static count of the source, not a trace of one pixel):
//! - Every expression naga evaluates (those in an `Emit` range) is counted once per scalar
//!   component of its result (a `vec3f` addition is 3), in one class:
//!   - `arith`: `+ - * / %` and negation; a matrix product counts its multiplies and adds
//!     (mat4x4 × vec4 = 4 × (4 + 3) = 28);
//!   - `logic`: comparisons, `& | ^ ! << >>`, `&& ||`, `select`, `all`/`any`/`isNan`;
//!   - `convert`: value conversions (`f32(u)`, `u32(x)`; bit casts are free);
//!   - `cheap`: math functions that are not transcendental (`min max clamp abs floor fract mix
//!     fma step smoothstep sign`, bit functions, packing, derivatives, ...); `dot`, `length`,
//!     `distance` and `normalize` count the components of their argument (`distance` and
//!     `normalize` twice: the difference / the scaling), and `length`, `distance` and
//!     `normalize` add one `transcendental` (the square root);
//!   - `transcendental`: `exp exp2 log log2 pow sin cos tan asin acos atan atan2` and the
//!     hyperbolic ones, `sqrt`, `inverseSqrt` (the GPU's special-function unit);
//!   - `texture`: `textureLoad` / `textureSample*` calls (one each, whatever the format);
//! - loads, stores, member and index accesses, constructors, swizzles and literals are free.
//! - A function call is inlined: the callee's counts are added at each call site (recursively)
//!   and the call itself is counted in `calls`.
//! - `if` and `switch` count their costliest branch (by total operations, a loop's body counted
//!   once): the longest path, not the sum.
//! - A loop's body (with its `continuing` block and `break if`) is reported separately, "per
//!   iteration", since its trip count is a runtime value; loops nest.

use glints_methods::MethodInfo;
use naga::{BinaryOperator as B, Expression as E, MathFunction as M, Statement as S, TypeInner as T};

/// Operations by class (see the module documentation for what falls into each).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCounts {
    pub arith: u64,
    pub logic: u64,
    pub convert: u64,
    pub cheap: u64,
    pub transcendental: u64,
    pub texture: u64,
    pub calls: u64,
}

impl OpCounts {
    fn add(&mut self, o: &OpCounts) {
        self.arith += o.arith;
        self.logic += o.logic;
        self.convert += o.convert;
        self.cheap += o.cheap;
        self.transcendental += o.transcendental;
        self.texture += o.texture;
        self.calls += o.calls;
    }

    /// Every operation but the calls (which are inlined).
    pub fn total(&self) -> u64 {
        self.arith + self.logic + self.convert + self.cheap + self.transcendental + self.texture
    }

    /// Floating-point and integer ALU work: arith + logic + convert + cheap + transcendental
    /// (the estimate set against the card's FP32 rate: one operation per lane and clock).
    pub fn alu(&self) -> u64 {
        self.arith + self.logic + self.convert + self.cheap + self.transcendental
    }
}

impl std::fmt::Display for OpCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ops (arith {}, logic {}, convert {}, cheap math {}, transcendental {}, texture {}; {} calls)",
            self.total(),
            self.arith,
            self.logic,
            self.convert,
            self.cheap,
            self.transcendental,
            self.texture,
            self.calls
        )
    }
}

/// The cost of a block: what runs once, and each loop's body per iteration.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Cost {
    pub once: OpCounts,
    /// One entry per loop, in source order: the cost of one iteration (with its own loops).
    pub loops: Vec<Cost>,
}

impl Cost {
    fn add(&mut self, o: &Cost) {
        self.once.add(&o.once);
        self.loops.extend(o.loops.iter().cloned());
    }

    /// The operations of one pass through the block (every loop body counted once).
    pub fn weight(&self) -> u64 {
        self.once.total() + self.loops.iter().map(Cost::weight).sum::<u64>()
    }

    fn write(&self, out: &mut String, indent: usize) {
        out.push_str(&format!("{}\n", self.once));
        for l in &self.loops {
            out.push_str(&format!("{:indent$}  loop, per iteration: ", "", indent = indent));
            l.write(out, indent + 2);
        }
    }
}

impl std::fmt::Display for Cost {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut s = String::new();
        self.write(&mut s, 0);
        f.write_str(s.trim_end())
    }
}

/// The counts of one method: `<id>_prepare` and `<id>_eval`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MethodOps {
    pub id: &'static str,
    pub prepare: Cost,
    pub eval: Cost,
}

/// Counts the operations of function `name` of a WGSL module (with everything it calls).
pub fn count_function(source: &str, name: &str) -> Result<Cost, String> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| format!("the WGSL does not parse:\n{}", e.emit_to_string(source)))?;
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
        .validate(&module)
        .map_err(|e| format!("the WGSL does not validate:\n{}", e.emit_to_string(source)))?;
    let (h, _) = module.functions.iter().find(|(_, f)| f.name.as_deref() == Some(name)).ok_or_else(|| format!("the module has no function `{name}`"))?;
    Ok(Counter { module: &module, info: &info }.function(h))
}

/// The counts of one registered method (its module as the renderer composes it).
pub fn method_ops(m: &'static MethodInfo) -> Result<MethodOps, String> {
    let src = glints_methods::shaders::compose(m, "");
    let pfx = glints_methods::hybrid::wgsl_prefix(m.id);
    let prepare = count_function(&src, &format!("{pfx}_prepare")).map_err(|e| format!("method `{}`: {e}", m.id))?;
    let eval = count_function(&src, &format!("{pfx}_eval")).map_err(|e| format!("method `{}`: {e}", m.id))?;
    Ok(MethodOps { id: m.id, prepare, eval })
}

struct Counter<'a> {
    module: &'a naga::Module,
    info: &'a naga::valid::ModuleInfo,
}

/// Scalar components of a type (1 for anything that is not a vector or matrix).
fn components(t: &T) -> u64 {
    match *t {
        T::Vector { size, .. } => size as u64,
        T::Matrix { columns, rows, .. } => columns as u64 * rows as u64,
        _ => 1,
    }
}

impl Counter<'_> {
    fn function(&self, h: naga::Handle<naga::Function>) -> Cost {
        let f = &self.module.functions[h];
        self.block(h, f, &f.body)
    }

    fn ty<'b>(&'b self, fh: naga::Handle<naga::Function>, e: naga::Handle<naga::Expression>) -> &'b T {
        self.info[fh][e].ty.inner_with(&self.module.types)
    }

    fn block(&self, fh: naga::Handle<naga::Function>, f: &naga::Function, b: &naga::Block) -> Cost {
        let mut c = Cost::default();
        for s in b.iter() {
            match s {
                S::Emit(range) => {
                    for e in range.clone() {
                        c.once.add(&self.expression(fh, f, e));
                    }
                }
                S::Block(inner) => c.add(&self.block(fh, f, inner)),
                S::If { accept, reject, .. } => {
                    let (a, r) = (self.block(fh, f, accept), self.block(fh, f, reject));
                    c.add(if a.weight() >= r.weight() { &a } else { &r });
                }
                S::Switch { cases, .. } => {
                    if let Some(worst) = cases.iter().map(|k| self.block(fh, f, &k.body)).max_by_key(Cost::weight) {
                        c.add(&worst);
                    }
                }
                S::Loop { body, continuing, .. } => {
                    let mut it = self.block(fh, f, body);
                    it.add(&self.block(fh, f, continuing));
                    c.loops.push(it);
                }
                S::Call { function, .. } => {
                    c.once.calls += 1;
                    c.add(&self.function(*function));
                }
                _ => {}
            }
        }
        c
    }

    fn expression(&self, fh: naga::Handle<naga::Function>, f: &naga::Function, e: naga::Handle<naga::Expression>) -> OpCounts {
        let mut o = OpCounts::default();
        let n = components(self.ty(fh, e));
        match f.expressions[e] {
            E::Binary { op, left, right } => match op {
                B::Add | B::Subtract | B::Divide | B::Modulo => o.arith += n,
                B::Multiply => {
                    o.arith += match (self.ty(fh, left), self.ty(fh, right)) {
                        // matrix (c columns, r rows) × vector (c): r dot products of length c.
                        (T::Matrix { columns, rows, .. }, T::Vector { .. }) => *rows as u64 * (2 * *columns as u64 - 1),
                        // vector (r) × matrix (c columns, r rows): c dot products of length r.
                        (T::Vector { .. }, T::Matrix { columns, rows, .. }) => *columns as u64 * (2 * *rows as u64 - 1),
                        // matrix (k columns, r rows) × matrix (c columns, k rows).
                        (T::Matrix { columns: k, rows, .. }, T::Matrix { columns, .. }) => *rows as u64 * *columns as u64 * (2 * *k as u64 - 1),
                        _ => n,
                    }
                }
                _ => o.logic += n,
            },
            E::Unary { op: naga::UnaryOperator::Negate, .. } => o.arith += n,
            E::Unary { .. } | E::Select { .. } | E::Relational { .. } => o.logic += n,
            E::As { convert: Some(_), .. } => o.convert += n,
            E::Derivative { .. } => o.cheap += n,
            E::ImageLoad { .. } | E::ImageSample { .. } => o.texture += 1,
            E::Math { fun, arg, .. } => {
                let a = components(self.ty(fh, arg));
                match fun {
                    M::Cos | M::Cosh | M::Sin | M::Sinh | M::Tan | M::Tanh | M::Acos | M::Asin | M::Atan | M::Atan2 | M::Asinh | M::Acosh | M::Atanh | M::Exp | M::Exp2 | M::Log | M::Log2 | M::Pow | M::Sqrt | M::InverseSqrt => {
                        o.transcendental += n
                    }
                    M::Dot => o.cheap += a,
                    M::Length => {
                        o.cheap += a;
                        o.transcendental += 1;
                    }
                    M::Distance | M::Normalize => {
                        o.cheap += 2 * a;
                        o.transcendental += 1;
                    }
                    _ => o.cheap += n,
                }
            }
            _ => {}
        }
        o
    }
}

/// `glints methods --ops`: the counts of every given method, as text.
pub fn describe(methods: &[&'static MethodInfo]) -> Result<String, String> {
    let mut out = String::from(
        "Static operation counts (WGSL through naga's IR; per scalar component; calls inlined; an if counts its costlier branch; loops per iteration; docs/integration.md):\n",
    );
    for &m in methods {
        let ops = method_ops(m)?;
        out.push_str(&format!("{}\n  prepare (per pixel): {}\n  eval (per pixel and light): {}\n", m.id, indent(&ops.prepare), indent(&ops.eval)));
    }
    Ok(out)
}

fn indent(c: &Cost) -> String {
    c.to_string().replace('\n', "\n    ")
}

#[cfg(test)]
mod tests {
    use super::*;

    const SNIPPET: &str = "
        fn helper(x: vec3f) -> f32 {
            return length(x) + 1.0;
        }
        fn f(a: vec3f, b: f32, m: mat4x4f, t: texture_2d<f32>) -> f32 {
            var acc = a * b + vec3f(1.0);
            let v = m * vec4f(a, 1.0);
            let k = u32(b);
            if b > 0.5 {
                acc = sin(acc);
            } else {
                acc = -acc;
            }
            for (var i = 0u; i < k; i++) {
                acc += textureLoad(t, vec2u(i, 0u), 0).xyz * exp(b);
            }
            return helper(acc) + dot(acc, acc) + v.x;
        }
    ";

    #[test]
    fn a_snippet_gives_the_counts_by_hand() {
        let c = count_function(SNIPPET, "f").unwrap();
        // Once: a * b (3) + vec3 (3); m * v4 (4 × 7 = 28); helper's `+ 1.0` (1); `helper +
        // dot` and `+ v.x` (2) = 37 arith; b > 0.5 (1 logic); u32(b) (1 convert); dot (3
        // cheap) and helper's length (3 cheap, 1 transcendental); of the branches sin(acc) (3
        // transcendental) and -acc (3 arith), equal in weight, the first; one call (helper).
        assert_eq!(c.once, OpCounts { arith: 37, logic: 1, convert: 1, cheap: 6, transcendental: 4, texture: 0, calls: 1 }, "{c}");
        // The loop, per iteration: i < k (1 logic), the texture load, * exp(b) (3 arith, 1
        // transcendental), += (3 arith), i++ (1 arith).
        assert_eq!(c.loops.len(), 1, "{c}");
        assert_eq!(c.loops[0].once, OpCounts { arith: 7, logic: 1, convert: 0, cheap: 0, transcendental: 1, texture: 1, calls: 0 }, "{c}");
        assert!(c.loops[0].loops.is_empty());
        assert_eq!(c.weight(), c.once.total() + c.loops[0].once.total());
    }

    #[test]
    fn the_costlier_branch_counts() {
        let src = "fn g(x: f32) -> f32 { var y = x; if x > 0.0 { y = x * x; } else { y = sqrt(x) + exp(x) + x; } return y; }";
        let c = count_function(src, "g").unwrap();
        // else: sqrt, exp (2 transcendental) + 2 adds = 4 > the accept branch's 1 multiply.
        assert_eq!((c.once.arith, c.once.transcendental, c.once.logic), (2, 2, 1), "{c}");
    }

    #[test]
    fn bad_input_is_named() {
        assert!(count_function("fn f( {", "f").unwrap_err().contains("does not parse"));
        assert!(count_function("fn f() {}", "nope").unwrap_err().contains("no function `nope`"));
    }

    #[test]
    fn every_method_is_counted() {
        for m in glints_methods::methods() {
            let ops = method_ops(m).unwrap_or_else(|e| panic!("{e}"));
            // Every method's eval does some arithmetic per light (at least the smooth lobe).
            assert!(ops.eval.weight() > 10, "{}: {}", m.id, ops.eval);
        }
    }
}
