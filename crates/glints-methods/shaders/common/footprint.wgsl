// The pixel footprint in UV, shared by the methods that walk UV cells (chermain2020,
// deliot2023, zirr2016).
//
// The pixel's unit disk maps to UV through the Jacobian J = [duv_dx duv_dy]; its image is the
// ellipse x^T (J J^T)^-1 x <= 1 (Heckbert 1989 §3.5: the EWA footprint). Its semi-axes are the
// singular values of J, the square roots of the eigenvalues of M = J J^T (the ellipse's quadric
// (J J^T)^-1 has the same eigenvectors and reciprocal eigenvalues), which needs no inverse and
// so also works for a singular J. J is first scaled to unit max-norm so tiny or huge
// derivatives neither underflow nor overflow in the squares.

struct FootprintAxes {
    // Semi-axis lengths in UV, major >= minor >= 0 (both 0 for a zero Jacobian).
    major: f32,
    minor: f32,
    // Unit direction of the major axis in UV (sign arbitrary); `fallback` where the footprint
    // has no direction (zero, or a circle to rounding).
    axis: vec2f,
}

fn footprint_axes(duv_dx: vec2f, duv_dy: vec2f, fallback: vec2f) -> FootprintAxes {
    var f = FootprintAxes(0.0, 0.0, fallback);
    let big = 1e8; // |duv| beyond 1e8 UV per pixel means nothing; keeps everything finite.
    let dx0 = clamp(duv_dx, vec2f(-big), vec2f(big));
    let dy0 = clamp(duv_dy, vec2f(-big), vec2f(big));
    let jscale = max(max(abs(dx0.x), abs(dx0.y)), max(abs(dy0.x), abs(dy0.y)));
    if jscale > 0.0 {
        let dx = dx0 / jscale;
        let dy = dy0 / jscale;
        let a = dx.x * dx.x + dy.x * dy.x;
        let b = dx.x * dx.y + dy.x * dy.y;
        let d = dx.y * dx.y + dy.y * dy.y;
        let lmax = 0.5 * (a + d) + sqrt(0.25 * (a - d) * (a - d) + b * b);
        let det = abs(dx.x * dy.y - dx.y * dy.x); // sqrt(det M) = |det J|
        let sl = sqrt(lmax);                       // lmax >= max(a, d) >= 1/2 after the scaling
        f.major = sl * jscale;
        f.minor = det / sl * jscale;               // sqrt(lmin) = sqrt(det M / lmax), no cancellation
        // Eigenvector of lmax: (b, lmax - a) or (lmax - d, b), whichever is longer (both are
        // valid; one vanishes when M is diagonal).
        let e1 = vec2f(b, lmax - a);
        let e2 = vec2f(lmax - d, b);
        let e = select(e2, e1, dot(e1, e1) >= dot(e2, e2));
        let el = length(e);
        if el > 1e-12 { f.axis = e / el; }
    }
    return f;
}
