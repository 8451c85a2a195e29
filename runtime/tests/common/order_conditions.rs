//! Runge–Kutta order conditions, for checking published tableaus rather than trusting their
//! transcription. A rooted tree is a multiset of child trees; its elementary weight at stage i
//! is Φ_i(t) = Π_children Σ_j a_ij Φ_j(child), its density γ(t) = |t| Π γ(child), and a method
//! has order p iff Σ b_i Φ_i(t) = 1/γ(t) for all trees with |t| ≤ p (Butcher).

pub struct RootedTree {
    pub order: usize,
    /// Indices of the children in the list of all trees.
    pub children: Vec<usize>,
}

/// All rooted trees up to `max_order`, each once, ordered by order.
pub fn rooted_trees(max_order: usize) -> Vec<RootedTree> {
    let mut trees = vec![RootedTree {
        order: 1,
        children: Vec::new(),
    }];
    for order in 2..=max_order {
        // Children as non-increasing index sequences, so each multiset appears once.
        let mut new_trees = Vec::new();
        let mut stack = vec![(Vec::<usize>::new(), order - 1, trees.len())];
        while let Some((children, remaining, bound)) = stack.pop() {
            if remaining == 0 {
                new_trees.push(RootedTree { order, children });
                continue;
            }
            for (child_idx, child) in trees[..bound].iter().enumerate() {
                if child.order <= remaining {
                    let mut extended = children.clone();
                    extended.push(child_idx);
                    stack.push((extended, remaining - child.order, child_idx + 1));
                }
            }
        }
        trees.extend(new_trees);
    }
    trees
}

/// Per tree: (order, 1/γ, Φ over all stages) for the coupling rows `a` (one per stage; a row
/// shorter than the stage count is padded with zeros, so explicit rows may have `i` entries).
pub fn elementary_weights(trees: &[RootedTree], a: &[&[f64]]) -> Vec<(usize, f64, Vec<f64>)> {
    let n_stages = a.len();
    let mut results: Vec<(usize, f64, Vec<f64>)> = Vec::with_capacity(trees.len());
    for tree in trees {
        let mut phi = vec![1.0; n_stages];
        let mut gamma = tree.order as f64;
        for &child_idx in &tree.children {
            let (_, inverse_gamma_child, phi_child) = &results[child_idx];
            gamma /= inverse_gamma_child;
            for (value, row) in phi.iter_mut().zip(a) {
                let coupled: f64 = row.iter().zip(phi_child).map(|(a, p)| a * p).sum();
                *value *= coupled;
            }
        }
        results.push((tree.order, 1.0 / gamma, phi));
    }
    results
}

/// Largest `|Σ w_i Φ_i(t) - scale(|t|)/γ(t)|` over trees of order `≤ max_order`.
pub fn worst_order_residual(
    weights: &[f64],
    trees: &[(usize, f64, Vec<f64>)],
    max_order: usize,
    scale: impl Fn(usize) -> f64,
) -> f64 {
    trees
        .iter()
        .filter(|(order, _, _)| *order <= max_order)
        .map(|(order, inverse_gamma, phi)| {
            let sum: f64 = weights.iter().zip(phi).map(|(w, p)| w * p).sum();
            (sum - scale(*order) * inverse_gamma).abs()
        })
        .fold(0.0, f64::max)
}
