//! Symbolic analysis: validation, AMD ordering, postordered elimination tree, column counts,
//! fundamental supernodes with relaxed amalgamation, front structures and assembly maps.

use crate::LdlError;

const NONE: usize = usize::MAX;

/// Relaxed amalgamation (CHOLMOD's defaults): column limits and explicit-zero fractions.
const NRELAX: [usize; 3] = [4, 16, 48];
const ZRELAX: [f64; 3] = [0.8, 0.1, 0.05];

/// Symbolic analysis of a symmetric sparsity pattern: fill-reducing ordering, elimination
/// tree, supernodes, static front structures and the index maps used by the assembly.
#[derive(Clone, Debug)]
pub struct Analysis {
    pub(crate) n: usize,
    /// Number of pattern entries (`cols.len()` of the input).
    pub(crate) nnz: usize,
    /// `perm[k]` = original index of the `k`-th eliminated variable.
    pub(crate) perm: Vec<usize>,
    /// First column of each supernode (length `nsuper + 1`).
    pub(crate) sn_first: Vec<usize>,
    /// Parent supernode, or `NONE` for a root.
    pub(crate) sn_parent: Vec<usize>,
    /// Static structure (own columns first, then the rows below), permuted indices.
    pub(crate) st_ptr: Vec<usize>,
    pub(crate) st_idx: Vec<usize>,
    /// Children of each supernode, increasing.
    pub(crate) ch_ptr: Vec<usize>,
    pub(crate) ch_idx: Vec<usize>,
    /// For each supernode, the position of each row of its structure below its own columns
    /// in the static structure of its parent.
    pub(crate) rel_ptr: Vec<usize>,
    pub(crate) rel_idx: Vec<usize>,
    /// Original entries per supernode: value index and position `lc · nfs + lr` in the
    /// static front (`nfs` = static structure length, `lr`/`lc` local row and column).
    pub(crate) am_ptr: Vec<usize>,
    pub(crate) am_val: Vec<u32>,
    pub(crate) am_pos: Vec<u32>,
    /// Input entries of each permuted variable's row of K (both triangles): used to set
    /// the zero-pivot tolerance of a variable whose column became negligible.
    pub(crate) var_ptr: Vec<usize>,
    pub(crate) var_ent: Vec<u32>,
    /// Permuted (row, column) of each input entry, in input order (for the scaling).
    pub(crate) ent_rc: Vec<(u32, u32)>,
    /// Two independent groups of subtrees for a parallel factorization: supernodes
    /// `[0, r[0])` and `[r[0], r[1])` (one task), `[r[1], r[2])` (the other), then
    /// `[r[2], ns)` after both (see [`best_split`]). `None`: no balanced split.
    pub(crate) split: Option<[usize; 3]>,
}

impl Analysis {
    /// Pattern of the UPPER triangle in CSR, 0-based: row `i` holds columns
    /// `row_ptr[i]..row_ptr[i+1]` of `cols`, each `col >= i`. Diagonal entries may be absent.
    /// Duplicates are allowed (their values are summed). Bad input gives an error.
    pub fn new(n: usize, row_ptr: &[usize], cols: &[usize]) -> Result<Analysis, LdlError> {
        validate(n, row_ptr, cols)?;
        if n >= u32::MAX as usize || cols.len() >= u32::MAX as usize {
            return Err(LdlError::TooLarge { n });
        }
        // The pattern of A + Aᵀ (diagonal included), built once for AMD and the split.
        let adj = adjacency(n, row_ptr, cols);
        let amd = Ordered::new(n, row_ptr, cols, amd_order(n, &adj)?);
        let amd_work = amd.work();
        let chosen = match split_order(n, &adj, &amd) {
            Some(p) => {
                let alt = Ordered::new(n, row_ptr, cols, p);
                let w = alt.work();
                let sub = subtree_work(&alt.parent, &column_work(&alt.cc));
                let bal = best_split(&alt.parent, &sub).map_or(0.0, |b| b.balance);
                if w <= SPLIT_MAX_WORK * amd_work && bal >= SPLIT_MIN_BALANCE {
                    alt
                } else {
                    amd
                }
            }
            None => amd,
        };
        let Ordered {
            perm,
            iperm,
            parent,
            cc,
        } = chosen;
        // By columns, unsorted (the static structures below are marked, then sorted).
        let colsl = permuted_lower(n, &iperm, row_ptr, cols, true);
        let sn_first = supernodes(n, &parent, &cc);
        let nsuper = sn_first.len() - 1;
        let mut sn_of = vec![0usize; n];
        for s in 0..nsuper {
            for x in &mut sn_of[sn_first[s]..sn_first[s + 1]] {
                *x = s;
            }
        }
        let sn_parent: Vec<usize> = (0..nsuper)
            .map(|s| {
                let p = parent[sn_first[s + 1] - 1];
                if p == NONE { NONE } else { sn_of[p] }
            })
            .collect();
        let mut nch = vec![0usize; nsuper + 1];
        for &p in &sn_parent {
            if p != NONE {
                nch[p + 1] += 1;
            }
        }
        for s in 0..nsuper {
            nch[s + 1] += nch[s];
        }
        let ch_ptr = nch.clone();
        let mut ch_idx = vec![0usize; ch_ptr[nsuper]];
        let mut fill = nch;
        for (s, &p) in sn_parent.iter().enumerate() {
            if p != NONE {
                ch_idx[fill[p]] = s;
                fill[p] += 1;
            }
        }
        // Static structures by the multifrontal union.
        let mut st_ptr = vec![0usize];
        let mut st_idx: Vec<usize> = Vec::new();
        let mut mark = vec![NONE; n];
        for s in 0..nsuper {
            let (f, l) = (sn_first[s], sn_first[s + 1]);
            let start = st_idx.len();
            st_idx.extend(f..l);
            for x in &mut mark[f..l] {
                *x = s;
            }
            for c in f..l {
                for &r in colsl.row(c) {
                    if mark[r] != s {
                        mark[r] = s;
                        st_idx.push(r);
                    }
                }
            }
            for &c in &ch_idx[ch_ptr[s]..ch_ptr[s + 1]] {
                let (cs, ce) = (st_ptr[c], st_ptr[c + 1]);
                let ck = sn_first[c + 1] - sn_first[c];
                for t in cs + ck..ce {
                    let r = st_idx[t];
                    if mark[r] != s {
                        mark[r] = s;
                        st_idx.push(r);
                    }
                }
            }
            st_idx[start + (l - f)..].sort_unstable();
            st_ptr.push(st_idx.len());
        }
        // Relative maps child -> parent.
        let mut pos = vec![NONE; n];
        let mut rel_ptr = vec![0usize];
        let mut rel_idx = Vec::new();
        for s in 0..nsuper {
            let p = sn_parent[s];
            let k = sn_first[s + 1] - sn_first[s];
            if p != NONE {
                for (t, &r) in st_idx[st_ptr[p]..st_ptr[p + 1]].iter().enumerate() {
                    pos[r] = t;
                }
                for &r in &st_idx[st_ptr[s] + k..st_ptr[s + 1]] {
                    rel_idx.push(pos[r]);
                }
            }
            rel_ptr.push(rel_idx.len());
        }
        // Assembly map of the original entries, bucketed by supernode.
        let mut am_ptr = vec![0usize; nsuper + 1];
        let mut ent: Vec<(usize, usize, usize)> = Vec::with_capacity(cols.len());
        let mut var_ptr = vec![0usize; n + 1];
        let mut ent_rc: Vec<(u32, u32)> = Vec::with_capacity(cols.len());
        for i in 0..n {
            for (e, &j) in cols
                .iter()
                .enumerate()
                .take(row_ptr[i + 1])
                .skip(row_ptr[i])
            {
                let (a, b) = (iperm[i], iperm[j]);
                let (r, c) = if a >= b { (a, b) } else { (b, a) };
                am_ptr[sn_of[c] + 1] += 1;
                ent.push((e, r, c));
                ent_rc.push((r as u32, c as u32));
                var_ptr[r + 1] += 1;
                if r != c {
                    var_ptr[c + 1] += 1;
                }
            }
        }
        for s in 0..nsuper {
            am_ptr[s + 1] += am_ptr[s];
        }
        for v in 0..n {
            var_ptr[v + 1] += var_ptr[v];
        }
        let mut var_ent = vec![0u32; var_ptr[n]];
        let mut vfill = var_ptr.clone();
        for &(e, r, c) in &ent {
            var_ent[vfill[r]] = e as u32;
            vfill[r] += 1;
            if r != c {
                var_ent[vfill[c]] = e as u32;
                vfill[c] += 1;
            }
        }
        let mut fillp = am_ptr.clone();
        let mut bucket = vec![(0usize, 0usize, 0usize); ent.len()];
        for &(e, r, c) in &ent {
            let s = sn_of[c];
            bucket[fillp[s]] = (e, r, c);
            fillp[s] += 1;
        }
        let mut am_val = Vec::with_capacity(bucket.len());
        let mut am_pos = Vec::with_capacity(bucket.len());
        for s in 0..nsuper {
            let nfs = st_ptr[s + 1] - st_ptr[s];
            if nfs * nfs >= u32::MAX as usize {
                return Err(LdlError::TooLarge { n });
            }
            for (t, &r) in st_idx[st_ptr[s]..st_ptr[s + 1]].iter().enumerate() {
                pos[r] = t;
            }
            for &(e, r, c) in &bucket[am_ptr[s]..am_ptr[s + 1]] {
                am_val.push(e as u32);
                am_pos.push(((c - sn_first[s]) * nfs + pos[r]) as u32);
            }
        }
        let sn_work: Vec<f64> = (0..nsuper)
            .map(|s| {
                let k = (sn_first[s + 1] - sn_first[s]) as f64;
                let nf = (st_ptr[s + 1] - st_ptr[s]) as f64;
                k * nf * nf
            })
            .collect();
        let sn_sub = subtree_work(&sn_parent, &sn_work);
        let split = best_split(&sn_parent, &sn_sub)
            .filter(|b| b.balance >= SPLIT_MIN_BALANCE)
            .map(|b| b.ranges);
        Ok(Analysis {
            n,
            nnz: cols.len(),
            split,
            perm,
            sn_first,
            sn_parent,
            st_ptr,
            st_idx,
            ch_ptr,
            ch_idx,
            rel_ptr,
            rel_idx,
            am_ptr,
            am_val,
            am_pos,
            var_ptr,
            var_ent,
            ent_rc,
        })
    }

    /// Matrix order.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Elimination order: `permutation()[k]` is the original index of the `k`-th eliminated
    /// variable (before delays reorder pivots within and across fronts).
    pub fn permutation(&self) -> &[usize] {
        &self.perm
    }

    /// First column (in the elimination order) of each supernode, followed by `n`.
    pub fn supernode_starts(&self) -> &[usize] {
        &self.sn_first
    }

    /// Order of the static front of supernode `s` (its columns plus the rows below them).
    pub fn front_order(&self, s: usize) -> usize {
        self.st_ptr[s + 1] - self.st_ptr[s]
    }

    /// The split of the supernodal tree for a two-thread factorization: supernodes
    /// `[0, r[1])` and `[r[1], r[2])` are two independent tasks, the rest (`[r[2], ..)`)
    /// follows them; `None` when no split balances.
    pub fn split(&self) -> Option<[usize; 3]> {
        self.split
    }

    /// Number of supernodes (fronts).
    pub fn supernodes(&self) -> usize {
        self.sn_first.len() - 1
    }

    /// Entries of `L` predicted by the static structure (dense fronts, no delays), diagonal
    /// excluded.
    pub fn predicted_factor_nnz(&self) -> usize {
        (0..self.supernodes())
            .map(|s| {
                let k = self.sn_first[s + 1] - self.sn_first[s];
                let nf = self.st_ptr[s + 1] - self.st_ptr[s];
                k * nf - k * (k + 1) / 2
            })
            .sum()
    }
}

/// A split ordering is kept when its work estimate (`Σ cc²` over the columns) is at most
/// this multiple of AMD's: the parallel factorization then still gains on two threads.
const SPLIT_MAX_WORK: f64 = 1.15;
/// Smallest share of the total work the lighter of the two parallel groups must carry for
/// the split to be used (below it the second thread idles most of the time).
const SPLIT_MIN_BALANCE: f64 = 0.3;

/// An elimination order with its postordered elimination tree (the order is composed with
/// the postorder of its tree) and column counts.
struct Ordered {
    perm: Vec<usize>,
    iperm: Vec<usize>,
    parent: Vec<usize>,
    cc: Vec<usize>,
}

impl Ordered {
    /// One permuted pattern and one elimination tree: a postorder is a topological order of
    /// the tree, so the tree of the postordered matrix is the same tree relabelled, and the
    /// column counts are read off the first pattern through the relabelling (both were
    /// recomputed from a second permuted pattern before: a third of the analysis).
    fn new(n: usize, row_ptr: &[usize], cols: &[usize], perm0: Vec<usize>) -> Self {
        let rows0 = permuted_lower(n, &inverse(&perm0), row_ptr, cols, false);
        let parent0 = etree(n, &rows0);
        let post = postorder(&parent0);
        let perm: Vec<usize> = post.iter().map(|&k| perm0[k]).collect();
        let iperm = inverse(&perm);
        let post_inv = inverse(&post);
        let mut parent = vec![NONE; n];
        for (v, &p) in parent0.iter().enumerate() {
            if p != NONE {
                parent[post_inv[v]] = post_inv[p];
            }
        }
        let cc = col_counts(n, &rows0, &post, &post_inv, &parent);
        Self {
            perm,
            iperm,
            parent,
            cc,
        }
    }
    /// Work estimate of the factorization: `Σ cc²`.
    fn work(&self) -> f64 {
        column_work(&self.cc).iter().sum()
    }
}

fn column_work(cc: &[usize]) -> Vec<f64> {
    cc.iter().map(|&c| (c * c) as f64).collect()
}

/// Work of each node's subtree (nodes in postorder: children before parents).
fn subtree_work(parent: &[usize], work: &[f64]) -> Vec<f64> {
    let mut sub = work.to_vec();
    for v in 0..parent.len() {
        if parent[v] != NONE {
            sub[parent[v]] += sub[v];
        }
    }
    sub
}

/// A two-way split of a postordered forest (see [`Analysis::split`]).
#[derive(Clone, Copy, Debug)]
struct Split {
    ranges: [usize; 3],
    /// The lighter group's share of the total work.
    balance: f64,
}

/// The split of a postordered tree into two groups of sibling subtrees that can be
/// eliminated independently: from the heaviest root, descend into the heaviest child while
/// it carries more than 65 % of its parent's subtree (a chain); at the node `T` reached,
/// divide its children, in order, where the two groups' work is most even.
fn best_split(parent: &[usize], sub: &[f64]) -> Option<Split> {
    let nn = parent.len();
    if nn < 3 {
        return None;
    }
    let mut first: Vec<usize> = (0..nn).collect();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); nn];
    for v in 0..nn {
        if parent[v] != NONE {
            let p = parent[v];
            first[p] = first[p].min(first[v]);
            children[p].push(v);
        }
    }
    let total: f64 = (0..nn).filter(|&v| parent[v] == NONE).map(|v| sub[v]).sum();
    if total <= 0.0 {
        return None;
    }
    let mut t = (0..nn)
        .filter(|&v| parent[v] == NONE)
        .max_by(|&a, &b| sub[a].total_cmp(&sub[b]))?;
    loop {
        let heavy = children[t]
            .iter()
            .copied()
            .max_by(|&a, &b| sub[a].total_cmp(&sub[b]));
        match heavy {
            Some(c) if sub[c] > 0.65 * sub[t] => t = c,
            _ => break,
        }
    }
    let ch = &children[t];
    if ch.len() < 2 {
        return None;
    }
    let all: f64 = ch.iter().map(|&c| sub[c]).sum();
    let mut acc = 0.0;
    let mut best: Option<(usize, f64)> = None;
    for (j, &c) in ch.iter().enumerate().take(ch.len() - 1) {
        acc += sub[c];
        let lighter = acc.min(all - acc);
        if best.is_none_or(|(_, b)| lighter > b) {
            best = Some((j, lighter));
        }
    }
    let (j, lighter) = best?;
    Some(Split {
        ranges: [first[ch[0]], first[ch[j + 1]], t],
        balance: lighter / total,
    })
}

/// A nested-dissection step on AMD's order, for a two-thread factorization. AMD orders the
/// KKT matrices of collocation problems as one chain along the time grid (each front's
/// only large child is the previous one), which leaves no independent subtrees. This cuts
/// the chain: `E` = the subtree of the column whose subtree carries closest to half the
/// work, `S` = its boundary (the neighbours of `E` outside it: the structure of that
/// column of `L`), `F` = the rest. The new order is `E` (in AMD's order, so its fronts are
/// AMD's), then `F` ([`f_order`]), then `S`: the trees of `E` and `F` are independent and
/// meet at the fronts of `S` (George's nested dissection, one level, on AMD's elimination
/// chain). `None` when there is no useful cut.
fn split_order(n: usize, adj: &Csr, amd: &Ordered) -> Option<Vec<usize>> {
    if n < 64 {
        return None;
    }
    let sub = subtree_work(&amd.parent, &column_work(&amd.cc));
    let total: f64 = (0..n)
        .filter(|&v| amd.parent[v] == NONE)
        .map(|v| sub[v])
        .sum();
    let (mut jstar, mut gap) = (NONE, f64::INFINITY);
    for (v, &w) in sub.iter().enumerate() {
        let g = (w - 0.5 * total).abs();
        if g < gap {
            (jstar, gap) = (v, g);
        }
    }
    if jstar == NONE || gap > 0.2 * total {
        return None;
    }
    let mut first: Vec<usize> = (0..n).collect();
    for v in 0..n {
        if amd.parent[v] != NONE {
            let p = amd.parent[v];
            first[p] = first[p].min(first[v]);
        }
    }
    let e_range = first[jstar]..jstar + 1;
    // 0: F, 1: E, 2: S.
    let mut class = vec![0u8; n];
    for k in e_range.clone() {
        class[amd.perm[k]] = 1;
    }
    for k in e_range.clone() {
        for &w in adj.row(amd.perm[k]) {
            if class[w] == 0 {
                class[w] = 2;
            }
        }
    }
    let s_count = class.iter().filter(|&&c| c == 2).count();
    let f_count = class.iter().filter(|&&c| c == 0).count();
    if s_count == 0 || f_count < 2 * s_count {
        return None;
    }
    let mut perm = Vec::with_capacity(n);
    perm.extend(e_range.map(|k| amd.perm[k]));
    perm.extend(f_order(amd, &class, adj));
    perm.extend(amd.perm.iter().copied().filter(|&v| class[v] == 2));
    Some(perm)
}

/// The order of `F` in [`split_order`]: by decreasing breadth-first distance from `S`
/// (through `F`, not through dense rows), AMD's order within a distance. AMD itself, run on
/// `F` alone or on `F ∪ S`, starts next to `S` (its vertices there have lost neighbours), so
/// that every front of `F` carries the rows of `S` (1.9× the work on the shuttle KKT
/// matrices); AMD's order reversed puts each time node's coupling variables before its
/// local ones (1.5×). Sweeping from the far end towards `S` by distance, locally in AMD's
/// order, gives AMD's work (within 0.1 % on the KKT matrices of `tests/data`).
fn f_order(amd: &Ordered, class: &[u8], adj: &Csr) -> Vec<usize> {
    let n = amd.perm.len();
    // BFS distance from S within F.
    let mut dist = vec![usize::MAX; n];
    let mut queue = std::collections::VecDeque::new();
    for v in 0..n {
        if class[v] == 2 {
            dist[v] = 0;
            queue.push_back(v);
        }
    }
    // Dense rows (AMD's rule: degree above 10 √n) would put everything at distance 1.
    let dense = ((10.0 * (n as f64).sqrt()) as usize).max(16);
    while let Some(v) = queue.pop_front() {
        // `adj` holds the diagonal: the degree is one less than the row's length.
        if adj.row(v).len() - 1 > dense {
            continue;
        }
        for &w in adj.row(v) {
            if class[w] == 0 && dist[w] == usize::MAX {
                dist[w] = dist[v] + 1;
                queue.push_back(w);
            }
        }
    }
    let mut f: Vec<usize> = (0..n).filter(|&v| class[v] == 0).collect();
    // Unreached vertices (another component) first: they are independent of S.
    f.sort_by_key(|&v| (std::cmp::Reverse(dist[v]), amd.iperm[v]));
    f
}

fn validate(n: usize, row_ptr: &[usize], cols: &[usize]) -> Result<(), LdlError> {
    if row_ptr.len() != n + 1 {
        return Err(LdlError::RowPtrLength {
            got: row_ptr.len(),
            expected: n + 1,
        });
    }
    if row_ptr[0] != 0 || row_ptr[n] != cols.len() {
        return Err(LdlError::RowPtrBounds {
            first: row_ptr[0],
            last: row_ptr[n],
            nnz: cols.len(),
        });
    }
    for i in 0..n {
        if row_ptr[i + 1] < row_ptr[i] {
            return Err(LdlError::RowPtrNotMonotone { row: i });
        }
    }
    for i in 0..n {
        for &c in &cols[row_ptr[i]..row_ptr[i + 1]] {
            if c >= n {
                return Err(LdlError::ColumnOutOfRange { row: i, col: c, n });
            }
            if c < i {
                return Err(LdlError::LowerEntry { row: i, col: c });
            }
        }
    }
    Ok(())
}

fn inverse(p: &[usize]) -> Vec<usize> {
    let mut q = vec![0usize; p.len()];
    for (k, &i) in p.iter().enumerate() {
        q[i] = k;
    }
    q
}

/// The full pattern of `A + Aᵀ` from its upper triangle, rows sorted, diagonal included:
/// AMD ignores the diagonal (the same ordering), and with at least n entries the `amd`
/// crate's debug assertion `nz - n` cannot underflow (it panicked in debug builds on patterns
/// with fewer off-diagonal entries than rows).
fn adjacency(n: usize, row_ptr: &[usize], cols: &[usize]) -> Csr {
    Csr::build(n, true, |f| {
        for i in 0..n {
            f(i, i);
            for &c in &cols[row_ptr[i]..row_ptr[i + 1]] {
                if c != i {
                    f(i, c);
                    f(c, i);
                }
            }
        }
    })
}

/// AMD on the full pattern `adj` of `A + Aᵀ` ([`adjacency`]).
fn amd_order(n: usize, adj: &Csr) -> Result<Vec<usize>, LdlError> {
    if n == 0 {
        return Ok(Vec::new());
    }
    let control = amd::Control::default();
    let (p, _, _) = amd::order::<usize>(n, &adj.ptr, &adj.idx, &control)
        .map_err(|s| LdlError::Ordering(format!("{s:?}")))?;
    if p.len() != n {
        return Err(LdlError::Ordering(format!(
            "permutation of length {}",
            p.len()
        )));
    }
    Ok(p)
}

/// A sparsity pattern in compressed rows: row `i` is `idx[ptr[i]..ptr[i + 1]]`.
struct Csr {
    ptr: Vec<usize>,
    idx: Vec<usize>,
}

impl Csr {
    fn rows(&self) -> usize {
        self.ptr.len() - 1
    }
    fn row(&self, i: usize) -> &[usize] {
        &self.idx[self.ptr[i]..self.ptr[i + 1]]
    }
    /// The pattern of the `(row, column)` pairs `each` produces (it is called twice: to
    /// count, then to fill); with `sorted`, rows sorted and without duplicates, otherwise in
    /// the order produced, duplicates kept (for the elimination tree, the column counts and
    /// the marked static structures, which do not depend on either). Two flat arrays instead
    /// of a vector per row: the analysis was dominated by the allocator (a quarter of its
    /// instructions in `Vec` growth on the 2,808-row shuttle KKT matrix).
    fn build(n: usize, sorted: bool, each: impl Fn(&mut dyn FnMut(usize, usize))) -> Csr {
        let mut start = vec![0usize; n + 1];
        each(&mut |r, _| start[r + 1] += 1);
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut idx = vec![0usize; start[n]];
        let mut pos = start.clone();
        each(&mut |r, c| {
            idx[pos[r]] = c;
            pos[r] += 1;
        });
        if !sorted {
            return Csr { ptr: start, idx };
        }
        let mut ptr = vec![0usize; n + 1];
        let mut out = 0;
        for r in 0..n {
            let seg = &mut idx[start[r]..start[r + 1]];
            seg.sort_unstable();
            let mut last = NONE;
            for t in start[r]..start[r + 1] {
                let v = idx[t];
                if v != last {
                    idx[out] = v;
                    out += 1;
                    last = v;
                }
            }
            ptr[r + 1] = out;
        }
        idx.truncate(out);
        Csr { ptr, idx }
    }
}

/// Permuted lower-triangle pattern without the diagonal: by rows (`by_column = false`: row
/// `k` = columns `c < k`) or by columns (column `c` = rows `r > c`), unsorted, duplicates
/// of the input kept.
fn permuted_lower(
    n: usize,
    iperm: &[usize],
    row_ptr: &[usize],
    cols: &[usize],
    by_column: bool,
) -> Csr {
    Csr::build(n, false, |f| {
        for i in 0..n {
            for &j in &cols[row_ptr[i]..row_ptr[i + 1]] {
                if i != j {
                    let (a, b) = (iperm[i], iperm[j]);
                    let (r, c) = if a > b { (a, b) } else { (b, a) };
                    if by_column { f(c, r) } else { f(r, c) }
                }
            }
        }
    })
}

/// Elimination tree (Liu's algorithm with path compression).
fn etree(n: usize, rows: &Csr) -> Vec<usize> {
    let mut parent = vec![NONE; n];
    let mut anc = vec![NONE; n];
    for k in 0..rows.rows() {
        let row = rows.row(k);
        for &r in row {
            let mut i = r;
            while i != NONE && i < k {
                let next = anc[i];
                anc[i] = k;
                if next == NONE {
                    parent[i] = k;
                }
                i = next;
            }
        }
    }
    parent
}

/// Postorder of a forest: `post[k]` = node visited `k`-th; children in increasing order.
fn postorder(parent: &[usize]) -> Vec<usize> {
    let n = parent.len();
    let mut head = vec![NONE; n];
    let mut next = vec![NONE; n];
    for j in (0..n).rev() {
        let p = parent[j];
        if p != NONE {
            next[j] = head[p];
            head[p] = j;
        }
    }
    let mut post = Vec::with_capacity(n);
    let mut stack = Vec::new();
    for (root, &pr) in parent.iter().enumerate() {
        if pr != NONE {
            continue;
        }
        stack.push(root);
        while let Some(&top) = stack.last() {
            let c = head[top];
            if c == NONE {
                stack.pop();
                post.push(top);
            } else {
                head[top] = next[c];
                stack.push(c);
            }
        }
    }
    post
}

/// Column counts of `L` (diagonal included) from the row subtrees, for the order `post` of
/// the rows of `rows` (row `k` of the matrix is `rows` row `post[k]`, its entries relabelled
/// by `post_inv`; `parent`: the elimination tree in that order).
fn col_counts(
    n: usize,
    rows: &Csr,
    post: &[usize],
    post_inv: &[usize],
    parent: &[usize],
) -> Vec<usize> {
    let mut mark = vec![NONE; n];
    let mut cnt = vec![1usize; n];
    for k in 0..rows.rows() {
        let row = rows.row(post[k]);
        mark[k] = k;
        for &r0 in row {
            let mut j = post_inv[r0];
            while mark[j] != k {
                mark[j] = k;
                cnt[j] += 1;
                j = parent[j];
            }
        }
    }
    cnt
}

/// Fundamental supernodes then relaxed amalgamation; returns the first column of each
/// supernode plus `n`.
fn supernodes(n: usize, parent: &[usize], cc: &[usize]) -> Vec<usize> {
    if n == 0 {
        return vec![0];
    }
    let mut nchild = vec![0usize; n];
    for &p in parent {
        if p != NONE {
            nchild[p] += 1;
        }
    }
    let mut first = vec![0usize];
    for j in 1..n {
        let chain = parent[j - 1] == j && cc[j - 1] == cc[j] + 1 && nchild[j] == 1;
        if !chain {
            first.push(j);
        }
    }
    first.push(n);
    let nf = first.len() - 1;
    let mut fsn = vec![0usize; n];
    for s in 0..nf {
        for x in &mut fsn[first[s]..first[s + 1]] {
            *x = s;
        }
    }
    let fparent: Vec<usize> = (0..nf)
        .map(|s| {
            let p = parent[first[s + 1] - 1];
            if p == NONE { NONE } else { fsn[p] }
        })
        .collect();
    // Groups grow downwards; group id = its top fundamental supernode.
    let mut grp: Vec<usize> = (0..nf).collect();
    let mut ncols: Vec<usize> = (0..nf).map(|s| first[s + 1] - first[s]).collect();
    let mut lead: Vec<usize> = (0..nf).map(|s| cc[first[s]]).collect();
    let mut zeros = vec![0usize; nf];
    for j in (0..nf.saturating_sub(1)).rev() {
        let g = grp[j + 1];
        if fparent[j] == NONE || grp[fparent[j]] != g {
            continue;
        }
        let ns = ncols[j] + ncols[g];
        let nlead = ncols[j] + lead[g];
        let nz = zeros[j] + zeros[g] + ncols[j] * (nlead - lead[j].min(nlead));
        let total = ns * nlead - ns * (ns - 1) / 2;
        let frac = nz as f64 / total as f64;
        let merge = ns <= NRELAX[0]
            || (ns <= NRELAX[1] && frac < ZRELAX[0])
            || (ns <= NRELAX[2] && frac < ZRELAX[1])
            || frac < ZRELAX[2];
        if merge {
            grp[j] = g;
            ncols[g] = ns;
            lead[g] = nlead;
            zeros[g] = nz;
        }
    }
    let mut out = vec![0usize];
    for j in 1..nf {
        if grp[j] != grp[j - 1] {
            out.push(first[j]);
        }
    }
    out.push(n);
    out
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;

    #[test]
    fn postorder_of_chain_and_forest() {
        // 0 -> 2, 1 -> 2, 3 root alone.
        let parent = vec![2, 2, NONE, NONE];
        assert_eq!(postorder(&parent), vec![0, 1, 2, 3]);
        let parent = vec![NONE, 0, 1];
        assert_eq!(postorder(&parent), vec![2, 1, 0]);
    }

    /// A dumped KKT matrix of `tests/data` with its AMD and split orderings.
    fn amd_and_split(name: &str) -> (crate::generate::UpperCsr, Ordered, Ordered) {
        let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
        let a = crate::generate::parse_triplets(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let (n, rp, cols) = (a.n, &a.row_ptr, &a.cols);
        let adj = adjacency(n, rp, cols);
        let amd = Ordered::new(n, rp, cols, amd_order(n, &adj).unwrap());
        let alt = Ordered::new(n, rp, cols, split_order(n, &adj, &amd).unwrap());
        (a, amd, alt)
    }

    /// The split ordering on real IPOPT KKT matrices (shuttle HS 20, first and 50th
    /// factorization): AMD's work (`Σ cc²`) to 1 % — measured 0.3 % less — and halves
    /// balanced to within 10 % (measured 49.1 % for the lighter one).
    #[test]
    fn split_order_keeps_amd_work_and_balances() {
        const WORK_TOL: f64 = 1.01;
        const MIN_BALANCE: f64 = 0.45;
        for name in ["kkt-n568-1.txt", "kkt-n568-50.txt"] {
            let (_, amd, alt) = amd_and_split(name);
            assert!(
                alt.work() <= WORK_TOL * amd.work(),
                "{name}: {} vs {}",
                alt.work(),
                amd.work()
            );
            let sub = subtree_work(&alt.parent, &column_work(&alt.cc));
            let b = best_split(&alt.parent, &sub).unwrap();
            assert!(b.balance >= MIN_BALANCE, "{name}: {b:?}");
            // A permutation.
            let mut seen = alt.perm.clone();
            seen.sort_unstable();
            assert!(seen.iter().enumerate().all(|(i, &v)| i == v), "{name}");
        }
    }

    /// `Ordered::new` relabels the first elimination tree and reads the column counts through
    /// the relabelling: the same tree and counts as recomputed from the postordered pattern,
    /// on the KKT matrices of `tests/data` in AMD's and the split's orders.
    #[test]
    fn relabelled_tree_and_counts_equal_recomputed() {
        for name in ["kkt-n568-1.txt", "kkt-n568-50.txt"] {
            let (a, amd, alt) = amd_and_split(name);
            let (n, rp, cols) = (a.n, &a.row_ptr, &a.cols);
            for o in [&amd, &alt] {
                let rows = permuted_lower(n, &o.iperm, rp, cols, false);
                let parent = etree(n, &rows);
                assert_eq!(parent, o.parent, "{name}");
                let id: Vec<usize> = (0..n).collect();
                assert_eq!(col_counts(n, &rows, &id, &id, &parent), o.cc, "{name}");
                // Postordered: every child before its parent.
                assert!(parent.iter().enumerate().all(|(v, &p)| p == NONE || p > v));
            }
        }
    }

    #[test]
    fn tridiagonal_is_one_chain() {
        // Tridiagonal 5x5: etree is a chain, column counts 2,2,2,2,1.
        let n = 5;
        let rows = Csr::build(n, true, |f| {
            for k in 1..n {
                f(k, k - 1);
            }
        });
        let parent = etree(n, &rows);
        assert_eq!(parent, vec![1, 2, 3, 4, NONE]);
        let id: Vec<usize> = (0..n).collect();
        assert_eq!(col_counts(n, &rows, &id, &id, &parent), vec![2, 2, 2, 2, 1]);
        // A chain with these counts is one fundamental supernode.
        assert_eq!(supernodes(n, &parent, &[2, 2, 2, 2, 1]), vec![0, 5]);
    }
}
