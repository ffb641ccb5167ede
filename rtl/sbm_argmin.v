// sbm_argmin: index and value of the minimum of N unsigned W-bit values, a registered binary tree.
// Ties go to the LARGEST index (OpenCV's StereoBM scans from the top and keeps the first strict minimum).
// The winner's neighbours come out with it (min_prev = in[idx-1], min_next = in[idx+1]; the winner's own
// value at either end), carried through the tree from the leaves instead of a wide multiplexer after it.
// far_min is the minimum over the inputs at least two indices from the winner (far_none: there are none),
// for OpenCV's uniqueness test; the tree computes it too, so no value has to wait for the winner and be
// compared with a broadcast threshold. Each node keeps, besides its winner, the minimum of its inputs
// that are not the winner's neighbours (ex), the minimum without its last input (nl) and without its
// first (nf), and whether the winner is its first (wf) or last (wl) input: when the winner comes from
// the right (higher) half, the left half's last input is its neighbour only if the winner is the right
// half's first input, so ex = min(R.ex, R.wf ? L.nl : L.min); mirrored for a winner from the left.
// FAR = 0 leaves the far minimum out (far_min = 0, far_none = 1): a node is then one compare and the
// multiplexers of its winner, its index and the neighbours (sbm_uniq tests uniqueness after the tree).
// HOP = 1 registers the outputs of every node above the groups (a level l with 2**l > LG) twice: those
// nodes join inputs from lane groups spread over the die, and the second register splits the route from a
// node to its parent into two, so that no route across the die ends in a node's compares.
// SPLIT = 1 gives the first level two clocks: its compares are registered (a copy for each multiplexed
// field, so no compare drives all of a node's multiplexers) beside a register on the inputs, and the
// multiplexers pick in the next clock, so no input route ends in a compare and a wide multiplexer at once.
// Latency: LAT = max(1, clog2(N)) enabled clocks, plus (HOP = 1) one for each level above the groups,
// max(0, LAT - floor(log2(LG))), plus SPLIT; one result per enabled clock. en may be NEN copies of
// one enable, so that no enable register drives the whole tree. With NEN < 2 * NGL (NGL = ceil(N / LG)
// groups of LG inputs) a node uses the copy of its first input's group (the last copy if there are fewer).
// With NEN >= 2 * NGL (LG a power of two) the nodes within a group use its copy en[group], and each node
// above them (spanning more than LG inputs, so sitting between groups) has its own: a comparing node the
// copy en[NGL + S / LG], S the first input of its right half (a group boundary, which no other node
// splits), a pass-through node en[NGL] (no node splits at input 0).
`default_nettype none
module sbm_argmin #(
    parameter integer N  = 64,
    parameter integer W  = 14,
    parameter integer IW = 6,   // >= clog2(N), >= 1
    parameter integer LG = 8,   // inputs per enable copy
    parameter integer NEN = 1,  // copies of the enable (see above): 1, up to NGL, or 2 * NGL
    parameter integer HOP = 0,  // 1: a second register on the outputs of the nodes above the groups
    parameter integer FAR = 1,  // 0: no far minimum (far_min = 0, far_none = 1), a compare per node only
    parameter integer SPLIT = 0 // 1: the first level's compares registered, its multiplexers a clock later
) (
    input  wire           clk,
    input  wire [NEN-1:0] en,
    input  wire [N*W-1:0] in,
    output wire [W-1:0]   min_val,
    output wire [IW-1:0]  min_idx,
    output wire [W-1:0]   min_prev,
    output wire [W-1:0]   min_next,
    output wire [W-1:0]   far_min,
    output wire           far_none
);
    localparam integer LAT = (N <= 2) ? 1 : $clog2(N);
    localparam integer NGL = (N + LG - 1) / LG;
    localparam integer UPPER = (NEN >= 2 * NGL) ? 1 : 0;   // the nodes above the groups have their own copies

    function integer lvl_n(input integer l);
        integer i, n;
        begin
            n = N;
            for (i = 0; i < l; i = i + 1) n = (n + 1) / 2;
            lvl_n = n;
        end
    endfunction

    function integer lvl_off(input integer l);
        integer i, n, o;
        begin
            n = N;
            o = 0;
            for (i = 0; i < l; i = i + 1) begin
                o = o + n;
                n = (n + 1) / 2;
            end
            lvl_off = o;
        end
    endfunction

    // the enable copy of node i of level l (l >= 1): see the header
    function integer node_en(input integer l, input integer i);
        integer f;
        begin
            f = i << l;
            if (UPPER != 0 && (1 << l) > LG)
                node_en = (2 * i + 1 < lvl_n(l - 1)) ? NGL + (f + (1 << (l - 1))) / LG : NGL;
            else
                node_en = (f / LG < NEN) ? f / LG : NEN - 1;
        end
    endfunction

    localparam integer TOTAL = lvl_off(LAT + 1);
    wire [W-1:0]  val [0:TOTAL-1];
    wire [IW-1:0] idx [0:TOTAL-1];
    wire [W-1:0]  prv [0:TOTAL-1];
    wire [W-1:0]  nxt [0:TOTAL-1];
    // W+1-bit minima: the top bit set means "no input" (larger than every value)
    localparam [W:0] NONE = {1'b1, {W{1'b0}}};
    wire [W:0]    exv [0:TOTAL-1];
    /* verilator lint_off UNUSEDSIGNAL */       // read only by the nodes' far minima (FAR = 1)
    wire [W:0]    nlv [0:TOTAL-1];
    wire [W:0]    nfv [0:TOTAL-1];
    wire          wfv [0:TOTAL-1];
    wire          wlv [0:TOTAL-1];
    /* verilator lint_on UNUSEDSIGNAL */

    // a <= b as the borrow of b - a: a carry chain (CCU2C on ECP5), which the synthesis tools otherwise
    // turn into several levels of LUTs and routes between them. On W+1 bits: the minima's width.
    function le_borrow(input [W:0] a, input [W:0] b);
        reg [W+1:0] d;
        begin
            d = {1'b0, b} - {1'b0, a};
            le_borrow = !d[W+1];
        end
    endfunction
    function [W:0] min2(input [W:0] a, input [W:0] b);
        min2 = le_borrow(a, b) ? a : b;
    endfunction

    // the leaves: the inputs, or (SPLIT = 1) the inputs registered beside the first level's compares.
    // One word per leaf, not one packed vector: Icarus re-evaluates every reader of a vector when any part
    // of it changes, which made each clock cost N x 3N part selects (about 150x slower at N = 128).
    wire [W-1:0] leaf [0:N-1];
    genvar l, i;
    generate
        for (i = 0; i < N; i = i + 1) begin : g_in
            if (SPLIT != 0) begin : g_reg
                reg [W-1:0] r;
                always @(posedge clk) if (en[node_en(1, i / 2)]) r <= in[i*W +: W];
                assign leaf[i] = r;
            end else begin : g_wire
                assign leaf[i] = in[i*W +: W];
            end
            assign val[i] = leaf[i];
            assign idx[i] = i[IW-1:0];
            assign prv[i] = leaf[(i > 0) ? i - 1 : 0];
            assign nxt[i] = leaf[(i < N - 1) ? i + 1 : N - 1];
            assign exv[i] = NONE;
            assign nlv[i] = NONE;
            assign nfv[i] = NONE;
            assign wfv[i] = 1'b1;
            assign wlv[i] = 1'b1;
        end
        for (l = 1; l <= LAT; l = l + 1) begin : g_lvl
            for (i = 0; i < lvl_n(l); i = i + 1) begin : g_node
                localparam integer GE  = node_en(l, i);
                localparam integer CMP = (2 * i + 1 < lvl_n(l - 1)) ? 1 : 0;   // two inputs (else: pass)
                localparam integer IL  = lvl_off(l-1) + 2*i;                  // left operand (lower indices)
                localparam integer IR  = IL + CMP;                            // right operand
                localparam integer O   = lvl_off(l) + i;
                localparam integer H   = (HOP != 0 && (1 << l) > LG) ? 1 : 0; // the second register
                wire e = en[GE];
                // The right operand holds the larger indices: it wins ties. A pass-through node "picks" left.
                /* verilator lint_off UNUSEDSIGNAL */  // unread by a SPLIT first level without FAR
                wire [W:0] lmin = {1'b0, val[IL]}, rmin = {1'b0, val[IR]};
                /* verilator lint_on UNUSEDSIGNAL */
                // the picks of the winner, its index, its neighbours (the far minimum takes the first)
                wire [3:0] right;
                if (SPLIT != 0 && l == 1) begin : g_split
                    // the compare a clock early, on the inputs (the leaves are their registered copy)
                    wire cmp_in = (CMP != 0) && le_borrow({1'b0, in[IR*W +: W]}, {1'b0, in[IL*W +: W]});
                    reg rv, rx, rp, rn;
                    (* keep *) always @(posedge clk) if (e) rv <= cmp_in;
                    (* keep *) always @(posedge clk) if (e) rx <= cmp_in;
                    (* keep *) always @(posedge clk) if (e) rp <= cmp_in;
                    (* keep *) always @(posedge clk) if (e) rn <= cmp_in;
                    assign right = {rn, rp, rx, rv};
                end else begin : g_cmp1
                    assign right = {4{(CMP != 0) && le_borrow(rmin, lmin)}};
                end
                reg [W-1:0]  v, vp, vn;
                reg [IW-1:0] x;
                always @(posedge clk) if (e) begin
                    v  <= right[0] ? val[IR] : val[IL];
                    x  <= right[1] ? idx[IR] : idx[IL];
                    vp <= right[2] ? prv[IR] : prv[IL];
                    vn <= right[3] ? nxt[IR] : nxt[IL];
                end
                sbm_delay #(.WIDTH(3 * W + IW), .LAT(H)) u_hop (
                    .clk(clk), .en(e), .d({v, x, vp, vn}), .q({val[O], idx[O], prv[O], nxt[O]}));
                if (FAR != 0) begin : g_far
                    reg [W:0] ex, nl, nf;
                    reg       wf, wl;
                    if (CMP != 0) begin : g_cmp
                        // winner from the right: min(R.ex, R.wf ? L.nl : L.min); from the left, mirrored.
                        // Both candidates' compares run side by side on registers (no multiplexer in front
                        // of a compare); the flags, the compares and `right` then pick.
                        wire [W:0] ex_r = wfv[IR] ? min2(exv[IR], nlv[IL]) : min2(exv[IR], lmin);
                        wire [W:0] ex_l = wlv[IL] ? min2(exv[IL], nfv[IR]) : min2(exv[IL], rmin);
                        always @(posedge clk) if (e) begin
                            ex <= right[0] ? ex_r : ex_l;
                            nl <= min2(lmin, nlv[IR]);
                            nf <= min2(nfv[IL], rmin);
                            wf <= !right[0] && wfv[IL];
                            wl <= right[0] && wlv[IR];
                        end
                    end else begin : g_pass
                        always @(posedge clk) if (e) begin
                            ex <= exv[IL]; nl <= nlv[IL]; nf <= nfv[IL]; wf <= wfv[IL]; wl <= wlv[IL];
                        end
                    end
                    sbm_delay #(.WIDTH(3 * W + 5), .LAT(H)) u_hop_far (
                        .clk(clk), .en(e), .d({ex, nl, nf, wf, wl}),
                        .q({exv[O], nlv[O], nfv[O], wfv[O], wlv[O]}));
                end else begin : g_nofar
                    assign exv[O] = NONE;
                    assign nlv[O] = NONE;
                    assign nfv[O] = NONE;
                    assign wfv[O] = 1'b1;
                    assign wlv[O] = 1'b1;
                end
            end
        end
    endgenerate
    assign min_val = val[lvl_off(LAT)];
    assign min_idx = idx[lvl_off(LAT)];
    assign min_prev = prv[lvl_off(LAT)];
    assign min_next = nxt[lvl_off(LAT)];
    assign far_min  = exv[lvl_off(LAT)][W-1:0];
    assign far_none = exv[lvl_off(LAT)][W];
endmodule
`default_nettype wire
