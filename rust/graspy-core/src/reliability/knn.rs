//! Seed 002 sections 4 and 4.3: reliability from experience. A distance-weighted k-nearest
//! neighbours rule in the (scaled) feature space gives each class's posterior
//!
//! ```text
//! P(w, g) = sum over the k nearest g_i of class w of K(d_i) / sum over all k of K(d_j),
//! K(d) = 1 / (1 + d / T)                                                  (section 4.1)
//! ```
//!
//! and the risk of predicting w under an error table E (Table 2) is
//! R(w, g) = sum over the real class v of P(v, g) E(w, v) (section 4.2; the seed prints
//! P(w-bar), which would make R independent of the real class: the posterior of the real class
//! is meant). Classes are indexed best first: 0 = A (returned), ..., 4 = E (not lifted).
//!
//! Validation follows section 4.3: leave-one-grasp-out (every sample of one configuration held
//! out at a time), K and T chosen by plain leave-one-out on the full set, and the size
//! sensitivity (random training subsets of given sizes, repeated).

use rand::seq::index::sample;
use rand::SeedableRng;
use rand_pcg::Pcg64;
use rayon::prelude::*;

/// The reliability classes, best first.
pub const CLASSES: [char; 5] = ['A', 'B', 'C', 'D', 'E'];
pub const NCLASS: usize = 5;

/// An error table E\[predicted\]\[real\], classes A..E.
pub type ErrorTable = [[f64; NCLASS]; NCLASS];

/// Seed 002 Table 2 as printed (rows predicted, columns real, both in the order E D C B A).
const TABLES_EDCBA: [(&str, [[f64; 5]; 5]); 3] = [
    (
        "2a",
        [
            [0.0, 0.5, 1.0, 1.0, 1.0],
            [1.0, 0.0, 0.5, 1.0, 1.0],
            [1.0, 1.0, 0.0, 0.5, 1.0],
            [1.0, 1.0, 1.0, 0.0, 0.5],
            [1.0, 1.0, 1.0, 1.0, 0.0],
        ],
    ),
    (
        "2b",
        [
            [0.0, 0.0, 1.0, 1.0, 1.0],
            [0.0, 0.0, 1.0, 1.0, 1.0],
            [1.0, 1.0, 0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0, 0.0, 0.0],
        ],
    ),
    (
        "2c",
        [
            [0.0, 0.0, 0.25, 0.5, 0.75],
            [0.25, 0.0, 0.0, 0.25, 0.5],
            [0.5, 0.25, 0.0, 0.0, 0.25],
            [0.75, 0.5, 0.25, 0.0, 0.0],
            [1.0, 0.75, 0.5, 0.25, 0.0],
        ],
    ),
];

/// The names of the shipped error tables.
pub const TABLE_NAMES: [&str; 3] = ["2a", "2b", "2c"];

/// Seed 002 Table 2 `name` ("2a", "2b", "2c"), re-indexed A..E.
pub fn error_table(name: &str) -> Option<ErrorTable> {
    let (_, t) = TABLES_EDCBA.iter().find(|(n, _)| *n == name)?;
    let mut out = [[0.0; NCLASS]; NCLASS];
    for (p, row) in out.iter_mut().enumerate() {
        for (r, cell) in row.iter_mut().enumerate() {
            // A..E index k is E..A index 4 - k.
            *cell = t[4 - p][4 - r];
        }
    }
    Some(out)
}

/// The kernel K(d) = 1 / (1 + d / T) of section 4.1.
#[inline]
pub fn kernel(d: f64, t: f64) -> f64 {
    1.0 / (1.0 + d / t)
}

/// The `k` nearest training samples of each query, nearest first: (index, distance), with
/// distances Euclidean after dividing each feature by `scales`. A training sample whose group
/// equals the query's group is skipped (leave-one-grasp-out; pass distinct groups, or none, to
/// keep all). Ties go to the lower index.
pub struct Neighbours {
    pub k: usize,
    pub index: Vec<usize>,
    pub distance: Vec<f64>,
    /// How many of the k slots of each query are filled (fewer when the training set is small).
    pub count: Vec<usize>,
}

pub fn neighbours(
    train: &[f64],
    train_groups: Option<&[i64]>,
    queries: &[f64],
    query_groups: Option<&[i64]>,
    dim: usize,
    scales: &[f64],
    k: usize,
) -> Neighbours {
    let n = train.len() / dim;
    let m = queries.len() / dim;
    let inv: Vec<f64> = scales.iter().map(|s| 1.0 / s).collect();
    let scaled = |rows: &[f64]| -> Vec<f64> { rows.chunks(dim).flat_map(|r| r.iter().zip(&inv).map(|(x, s)| x * s)).collect() };
    let train_s = scaled(train);
    let query_s = scaled(queries);
    let per_query: Vec<(Vec<(f64, usize)>, usize)> = (0..m)
        .into_par_iter()
        .map(|q| {
            let x = &query_s[q * dim..(q + 1) * dim];
            let group = query_groups.map(|g| g[q]);
            // A sorted list of the best k squared distances (k is small).
            let mut best: Vec<(f64, usize)> = Vec::with_capacity(k + 1);
            for i in 0..n {
                if let (Some(g), Some(tg)) = (group, train_groups) {
                    if tg[i] == g {
                        continue;
                    }
                }
                let y = &train_s[i * dim..(i + 1) * dim];
                let d2: f64 = x.iter().zip(y).map(|(a, b)| (a - b) * (a - b)).sum();
                if best.len() == k && d2 >= best[k - 1].0 {
                    continue;
                }
                let at = best.partition_point(|&(bd, _)| bd <= d2);
                best.insert(at, (d2, i));
                best.truncate(k);
            }
            let count = best.len();
            (best, count)
        })
        .collect();
    let mut index = vec![usize::MAX; m * k];
    let mut distance = vec![f64::INFINITY; m * k];
    let mut count = Vec::with_capacity(m);
    for (q, (best, c)) in per_query.into_iter().enumerate() {
        for (slot, (d2, i)) in best.into_iter().enumerate() {
            index[q * k + slot] = i;
            distance[q * k + slot] = d2.sqrt();
        }
        count.push(c);
    }
    Neighbours { k, index, distance, count }
}

/// The posteriors P(class, query) from the first `k` of each query's neighbours (section 4.1).
/// A query without neighbours gets the uniform posterior.
pub fn posteriors(nb: &Neighbours, labels: &[u8], k: usize, t: f64) -> Vec<[f64; NCLASS]> {
    let m = nb.count.len();
    (0..m)
        .map(|q| {
            let mut p = [0.0; NCLASS];
            let used = nb.count[q].min(k);
            let mut total = 0.0;
            for slot in 0..used {
                let w = kernel(nb.distance[q * nb.k + slot], t);
                p[labels[nb.index[q * nb.k + slot]] as usize] += w;
                total += w;
            }
            if total > 0.0 {
                p.iter_mut().for_each(|x| *x /= total);
            } else {
                p = [1.0 / NCLASS as f64; NCLASS];
            }
            p
        })
        .collect()
}

/// The most probable class (section 4.1's F); ties go to the less reliable class.
pub fn most_probable(p: &[f64; NCLASS]) -> u8 {
    let mut best = NCLASS - 1;
    for c in (0..NCLASS).rev() {
        if p[c] > p[best] {
            best = c;
        }
    }
    best as u8
}

/// R(w) for every predicted class w (section 4.2).
pub fn risks(p: &[f64; NCLASS], table: &ErrorTable) -> [f64; NCLASS] {
    let mut r = [0.0; NCLASS];
    for (w, row) in table.iter().enumerate() {
        r[w] = row.iter().zip(p).map(|(e, pv)| e * pv).sum();
    }
    r
}

/// The class of least risk (section 4.2's F); ties go to the less reliable class.
pub fn least_risk(p: &[f64; NCLASS], table: &ErrorTable) -> u8 {
    let r = risks(p, table);
    let mut best = NCLASS - 1;
    for c in (0..NCLASS).rev() {
        if r[c] < r[best] - 1e-15 {
            best = c;
        }
    }
    best as u8
}

/// The mean error E(predicted, real) over a set of predictions.
pub fn mean_error(predicted: &[u8], real: &[u8], table: &ErrorTable) -> f64 {
    if predicted.is_empty() {
        return f64::NAN;
    }
    predicted.iter().zip(real).map(|(&p, &r)| table[p as usize][r as usize]).sum::<f64>() / predicted.len() as f64
}

/// Class frequencies (the priors of Table 1).
pub fn priors(labels: &[u8]) -> [f64; NCLASS] {
    let mut p = [0.0; NCLASS];
    for &l in labels {
        p[l as usize] += 1.0;
    }
    let n = labels.len().max(1) as f64;
    p.map(|x| x / n)
}

/// Table 5's "Random" column: the probability of an error of type t = |predicted - real| when
/// the prediction is drawn from the class priors independently of the real class.
pub fn random_error_types(priors: &[f64; NCLASS]) -> [f64; NCLASS] {
    let mut out = [0.0; NCLASS];
    for i in 0..NCLASS {
        for j in 0..NCLASS {
            out[i.abs_diff(j)] += priors[i] * priors[j];
        }
    }
    out
}

/// Table 5's error-type composition: the fraction of predictions with |predicted - real| = t.
pub fn error_types(predicted: &[u8], real: &[u8]) -> [f64; NCLASS] {
    let mut out = [0.0; NCLASS];
    for (&p, &r) in predicted.iter().zip(real) {
        out[(p as usize).abs_diff(r as usize)] += 1.0;
    }
    let n = predicted.len().max(1) as f64;
    out.map(|x| x / n)
}

/// Table 6's detailed table: the fraction of all predictions that were class `row` when the
/// real class was `column`.
pub fn confusion(predicted: &[u8], real: &[u8]) -> [[f64; NCLASS]; NCLASS] {
    let mut out = [[0.0; NCLASS]; NCLASS];
    for (&p, &r) in predicted.iter().zip(real) {
        out[p as usize][r as usize] += 1.0;
    }
    let n = predicted.len().max(1) as f64;
    out.map(|row| row.map(|x| x / n))
}

/// The experience a validation runs on.
pub struct Experience<'a> {
    pub features: &'a [f64],
    pub labels: &'a [u8],
    /// Configuration of each sample: leave-one-grasp-out holds out one group at a time.
    pub groups: &'a [i64],
    pub dim: usize,
    pub scales: &'a [f64],
}

impl Experience<'_> {
    fn len(&self) -> usize {
        self.labels.len()
    }
}

/// Leave-one-grasp-out posteriors: each sample's from every sample of the other configurations.
pub fn leave_one_grasp_out(x: &Experience, k: usize, t: f64) -> Vec<[f64; NCLASS]> {
    let nb = neighbours(x.features, Some(x.groups), x.features, Some(x.groups), x.dim, x.scales, k);
    posteriors(&nb, x.labels, k, t)
}

/// Section 4.3's choice of K and T: the pair of least mean error under `table`, by plain
/// leave-one-out (each sample held out alone) on the full set. Returns (K, T, error); ties go
/// to the smaller K, then the smaller T.
pub fn choose_k_t(x: &Experience, ks: &[usize], ts: &[f64], table: &ErrorTable) -> (usize, f64, f64) {
    let own: Vec<i64> = (0..x.len() as i64).collect();
    let kmax = ks.iter().copied().max().unwrap_or(1).max(1);
    let nb = neighbours(x.features, Some(&own), x.features, Some(&own), x.dim, x.scales, kmax);
    let mut best = (ks[0], ts[0], f64::INFINITY);
    for &k in ks {
        for &t in ts {
            let p = posteriors(&nb, x.labels, k, t);
            let predicted: Vec<u8> = p.iter().map(|p| least_risk(p, table)).collect();
            let e = mean_error(&predicted, x.labels, table);
            if e < best.2 - 1e-12 {
                best = (k, t, e);
            }
        }
    }
    best
}

/// Section 4.3's size sensitivity: for each size, `repeats` times, every configuration is held
/// out in turn and predicted from a random subset of that size of the other configurations'
/// samples; the mean error under each table, averaged over the repeats. Returns, per size, the
/// mean and standard deviation over repeats for each table.
pub fn size_sensitivity(
    x: &Experience,
    sizes: &[usize],
    repeats: usize,
    seed: u64,
    k: usize,
    t: f64,
    tables: &[ErrorTable],
) -> Vec<Vec<(f64, f64)>> {
    let mut groups: Vec<i64> = x.groups.to_vec();
    groups.sort_unstable();
    groups.dedup();
    sizes
        .iter()
        .enumerate()
        .map(|(si, &size)| {
            let runs: Vec<Vec<f64>> = (0..repeats)
                .into_par_iter()
                .map(|r| {
                    let mut rng = Pcg64::seed_from_u64(seed ^ ((si as u64) << 32) ^ r as u64);
                    let mut predicted = vec![Vec::with_capacity(x.len()); tables.len()];
                    let mut real = Vec::with_capacity(x.len());
                    for &g in &groups {
                        let held: Vec<usize> = (0..x.len()).filter(|&i| x.groups[i] == g).collect();
                        let pool: Vec<usize> = (0..x.len()).filter(|&i| x.groups[i] != g).collect();
                        let take = size.min(pool.len());
                        let mut chosen: Vec<usize> = sample(&mut rng, pool.len(), take).into_iter().map(|j| pool[j]).collect();
                        // In experience order, so that neighbour ties break as in leave-one-grasp-out.
                        chosen.sort_unstable();
                        let train: Vec<f64> = chosen.iter().flat_map(|&i| x.features[i * x.dim..(i + 1) * x.dim].iter().copied()).collect();
                        let labels: Vec<u8> = chosen.iter().map(|&i| x.labels[i]).collect();
                        let queries: Vec<f64> = held.iter().flat_map(|&i| x.features[i * x.dim..(i + 1) * x.dim].iter().copied()).collect();
                        let nb = neighbours(&train, None, &queries, None, x.dim, x.scales, k);
                        let p = posteriors(&nb, &labels, k, t);
                        for (ti, table) in tables.iter().enumerate() {
                            predicted[ti].extend(p.iter().map(|p| least_risk(p, table)));
                        }
                        real.extend(held.iter().map(|&i| x.labels[i]));
                    }
                    tables.iter().enumerate().map(|(ti, table)| mean_error(&predicted[ti], &real, table)).collect()
                })
                .collect();
            (0..tables.len())
                .map(|ti| {
                    let values: Vec<f64> = runs.iter().map(|r| r[ti]).collect();
                    // About the first value, so that equal runs give exactly that value and 0 spread.
                    let first = values.first().copied().unwrap_or(0.0);
                    let mean = first + values.iter().map(|v| v - first).sum::<f64>() / values.len().max(1) as f64;
                    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / values.len().max(1) as f64;
                    (mean, var.sqrt())
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_read_as_printed() {
        let a = error_table("2a").unwrap();
        // Predicting D when the outcome is C (one class lower) is half a failure.
        assert_eq!(a[3][2], 0.5);
        assert_eq!(a[2][3], 1.0);
        let c = error_table("2c").unwrap();
        // Predicting A when the outcome is E: 1.0; E when A: 0.75.
        assert_eq!(c[0][4], 1.0);
        assert_eq!(c[4][0], 0.75);
        for name in TABLE_NAMES {
            let t = error_table(name).unwrap();
            assert!((0..5).all(|i| t[i][i] == 0.0));
        }
    }

    #[test]
    fn random_baseline_matches_seed_table_5() {
        // Light/High priors of Table 1 (E D C B A = 14.2, 26.9, 15.6, 10.6, 32.8 %).
        let p = [0.328, 0.106, 0.156, 0.269, 0.142];
        let r = random_error_types(&p);
        let seed = [0.235, 0.262, 0.203, 0.207, 0.093];
        for (a, b) in r.iter().zip(seed) {
            assert!((a - b).abs() < 0.0015, "{r:?}");
        }
    }
}
