# graph_match.awk - do two graph dumps (docs/graph-format.md) map the same
# topology?  The first file is the reference, the second the one checked.
#
#   awk -v tol=30 -v extra=0 -f graph_match.awk REF.graph OTHER.graph
#
# Nodes fall into four classes, each compared in the order the robot made
# them (the file's order):
#   decision  same count; each with the same heading, the same pathway kind
#             in every direction and links in the same directions
#   unknown   same count; each with the same heading
#   contact   landmarks where the wall was gained or lost: same count, each
#             with the same event
#   step      landmarks where the wall jumped closer or further: each of the
#             reference's must have one of the same event within tol in the
#             other; the other may have at most `extra` more (0: the counts
#             must be equal)
#             With -v flips=N (N > 0) contacts are paired by place instead
#             (each with the nearest unused one of the same event), and up
#             to N of the reference's may pair with a step of the other in
#             their stead: a loss with a "further", a gain with a "closer"
#             (the wall beyond an end just within the IR's reach or just out
#             of it); the counts may then differ by as many.
#   edge      a "further" step the loss of the wall follows within 10 cm: the
#             end of the wall seen at a slant, whose last readings may or may
#             not rise far enough to count as a step before contact is lost.
#             Marginal in any run, so counted and shown, not compared.
# and every node paired this way must lie within tol cm (robot frame) of
# its partner.  Prints one line per class and the largest distance; exits
# 1, saying why, when anything differs.  POSIX awk: CI has no python.
BEGIN {
    if (tol == "") tol = 30
    if (extra == "") extra = 0
    if (flips == "") flips = 0
    bad = 0
}
FNR == 1 { f++ }
$1 != "node" { next }
{
    delete kv
    for (i = 2; i <= NF; i++) {
        p = index($i, "=")
        kv[substr($i, 1, p - 1)] = substr($i, p + 1)
    }
    t = kv["type"]
    ev = kv["event"]
    c = t == "decision" ? "decision" : t == "unknown" ? "unknown" : (ev == "gain" || ev == "loss") ? "contact" : "step"
    n = ++cnt[f, c]
    X[f, c, n] = kv["x"] + 0
    Y[f, c, n] = kv["y"] + 0
    E[f, c, n] = ev
    H[f, c, n] = kv["heading"]
    P[f, c, n] = kv["path"]
    # which directions have a link: "-" none, "x" one
    split(kv["links"], lk, ",")
    pat = ""
    for (k = 1; k <= 4; k++) pat = pat (lk[k] == "-" ? "-" : "x")
    K[f, c, n] = pat
    # the wall's end at a slant: a further step, then the loss just after
    if (ev == "loss" && lastc[f] == "step" && E[f, "step", lastn[f]] == "further" &&
        sqrt((X[f, "step", lastn[f]] - X[f, c, n]) ^ 2 + (Y[f, "step", lastn[f]] - Y[f, c, n]) ^ 2) <= 10) {
        EDGE[f, lastn[f]] = 1
        edges[f]++
    }
    lastc[f] = c
    lastn[f] = n
}
function dist(c, i, j) { return sqrt((X[1, c, i] - X[2, c, j]) ^ 2 + (Y[1, c, i] - Y[2, c, j]) ^ 2) }
function fail(msg) { print "graph_match: " msg; bad = 1 }
function in_order(c,    i, d, worst) {
    worst = 0
    if (cnt[1, c] + 0 != cnt[2, c] + 0) {
        fail(c " nodes: " cnt[1, c] + 0 " in the reference, " cnt[2, c] + 0 " here")
        return
    }
    for (i = 1; i <= cnt[1, c]; i++) {
        d = dist(c, i, i)
        if (d > worst) worst = d
        if (d > tol) fail(sprintf("%s node %d: %.1f cm from the reference's (%d,%d) here (%d,%d)", c, i, d, X[1, c, i], Y[1, c, i], X[2, c, i], Y[2, c, i]))
        if (H[1, c, i] != H[2, c, i]) fail(c " node " i ": heading " H[2, c, i] ", the reference " H[1, c, i])
        if (E[1, c, i] != E[2, c, i]) fail(c " node " i ": event " E[2, c, i] ", the reference " E[1, c, i])
        if (c == "decision" && P[1, c, i] != P[2, c, i]) fail("decision node " i ": pathways " P[2, c, i] ", the reference " P[1, c, i])
        if (c == "decision" && K[1, c, i] != K[2, c, i]) fail("decision node " i ": links " K[2, c, i] ", the reference " K[1, c, i])
    }
    printf "%-8s %3d %3d  max %5.1f cm\n", c, cnt[1, c], cnt[2, c], worst
    if (worst > maxd) maxd = worst
}
# Contacts paired by place; a reference contact with no partner may pair
# with a step of the other (a loss with a further, a gain with a closer),
# at most `flips` of them (flipped[] keeps those steps from the steps'
# own pairing).
function by_place_contacts(    i, j, d, best, bd, want, nflip, worst) {
    worst = 0
    nflip = 0
    for (i = 1; i <= cnt[1, "contact"]; i++) {
        best = -1
        for (j = 1; j <= cnt[2, "contact"]; j++) {
            if (cused[j] || E[2, "contact", j] != E[1, "contact", i]) continue
            d = sqrt((X[1, "contact", i] - X[2, "contact", j]) ^ 2 + (Y[1, "contact", i] - Y[2, "contact", j]) ^ 2)
            if (best < 0 || d < bd) { best = j; bd = d }
        }
        if (best >= 0 && bd <= tol) {
            cused[best] = 1
            if (bd > worst) worst = bd
            continue
        }
        want = E[1, "contact", i] == "loss" ? "further" : "closer"
        best = -1
        for (j = 1; j <= cnt[2, "step"]; j++) {
            if (flipped[j] || E[2, "step", j] != want) continue
            d = sqrt((X[1, "contact", i] - X[2, "step", j]) ^ 2 + (Y[1, "contact", i] - Y[2, "step", j]) ^ 2)
            if (best < 0 || d < bd) { best = j; bd = d }
        }
        if (best >= 0 && bd <= tol && nflip < flips + 0) {
            flipped[best] = 1
            nflip++
            if (bd > worst) worst = bd
        } else {
            fail(sprintf("contact landmark %d (%s at %d,%d) has no partner within %g cm", i, E[1, "contact", i], X[1, "contact", i], Y[1, "contact", i], tol))
        }
    }
    d = cnt[1, "contact"] - cnt[2, "contact"]
    if (d < 0) d = -d
    if (d > nflip) fail("contact nodes: " cnt[1, "contact"] + 0 " in the reference, " cnt[2, "contact"] + 0 " here")
    printf "%-8s %3d %3d  max %5.1f cm (%d read as a step)\n", "contact", cnt[1, "contact"], cnt[2, "contact"], worst, nflip
    if (worst > maxd) maxd = worst
}

END {
    if (f != 2) { print "graph_match: need two graph files"; exit 2 }
    print "class    ref other"
    in_order("decision")
    in_order("unknown")
    if (flips + 0 > 0) by_place_contacts()
    else in_order("contact")
    # step landmarks: each reference step to the nearest unused one of the same event
    worst = 0
    for (i = 1; i <= cnt[1, "step"]; i++) {
        if (EDGE[1, i]) continue
        best = -1
        for (j = 1; j <= cnt[2, "step"]; j++) {
            if (used[j] || flipped[j] || EDGE[2, j] || E[2, "step", j] != E[1, "step", i]) continue
            d = dist("step", i, j)
            if (best < 0 || d < bd) { best = j; bd = d }
        }
        if (best < 0 || bd > tol) {
            fail(sprintf("step landmark %d (%s at %d,%d) has no partner within %g cm", i, E[1, "step", i], X[1, "step", i], Y[1, "step", i], tol))
        } else {
            used[best] = 1
            if (bd > worst) worst = bd
        }
    }
    s1 = cnt[1, "step"] - edges[1]
    s2 = cnt[2, "step"] - edges[2]
    printf "%-8s %3d %3d  max %5.1f cm\n", "step", s1, s2, worst
    printf "%-8s %3d %3d  (not compared)\n", "edge", edges[1], edges[2]
    if (worst > maxd) maxd = worst
    if (s2 - s1 > extra + 0 || (extra + 0 == 0 && s2 != s1))
        fail("step landmarks: " s2 " here against the reference's " s1 " (at most " extra + 0 " more allowed)")
    printf "largest distance between paired nodes: %.1f cm (tolerance %g)\n", maxd, tol
    exit bad
}
