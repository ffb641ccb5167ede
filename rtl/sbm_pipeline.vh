// sbm_pipeline.vh: the pipeline's contract, defined once. `include it inside the body of every module that
// needs a part of it (no include guard: each module needs its own copy of these declarations).
//   - the lane grouping of the disparity lanes (SBM_LG) and the number of lane groups
//   - the latency of every datapath stage, in enabled clocks (docs/architecture.md has the table)
//   - the layout of the packed vectors of enable copies: the core's leaves (en_v), the cost's and the
//     decision's
//   - the fields of the configuration word that travels with a frame, and of the obstacle records
//   - SBM_REQUIRE, the parameter checks at elaboration
/* verilator lint_off UNUSEDPARAM */

// ---- lane groups: the disparity lanes share enable copies, RAMs and uniqueness ORs in groups of SBM_LG
localparam integer SBM_LG = 8;
localparam integer SBM_LG_LOG = 3;                         // log2(SBM_LG)
function integer sbm_ng(input integer ndisp);              // lane groups
    sbm_ng = (ndisp + SBM_LG - 1) / SBM_LG;
endfunction

// ---- stage latencies (enabled clocks)
localparam integer SBM_LAT_WIN = 6;                        // sbm_window: step -> prefiltered column
localparam integer SBM_LAT_W = SBM_LAT_WIN + 1;            // sbm_window + sbm_mind_shift: step -> the columns
                                                           // the cost compares
// sbm_prefilter_norm (PREFILTER = 2), in front of the window: its stages and two adder trees of SIZE inputs
function integer sbm_lat_pf(input integer prefilter, input integer size);
    sbm_lat_pf = (prefilter == 2) ? 11 + 2 * $clog2(size) : 0;
endfunction
localparam integer SBM_LAT_Z = 19;                         // sbm_depth: minDisparity offset, operand register,
                                                           // sbm_divider (QW 16)
localparam integer SBM_LAT_LR_EXTRA = 6;                   // sbm_lr_check beyond its NDISP-step delay line:
                                                           // stage A, X, two multiplexer levels, the test,
                                                           // the output
function integer sbm_lat_lr(input integer ndisp);          // sbm_lr_check
    sbm_lat_lr = ndisp + SBM_LAT_LR_EXTRA;
endfunction
// With the border datapath built in (the left-right check, LR_CHECK = 1, or a negative minDisparity,
// MIN_DISP_MIN < 0), the cost reads the right view BLOCK/2 - 1 columns ahead of the left (the left view,
// its column address and flags wait that long in front of the cost); the check follows the decision.
function integer sbm_lat_lr_lead(input integer borders, input integer block);
    sbm_lat_lr_lead = (borders != 0) ? block / 2 - 1 : 0;
endfunction
localparam integer SBM_LAT_DEC_REST = 16;                  // sbm_decide after its argmin tree
function integer sbm_lat_c(input integer incremental, input integer block);   // the cost
    sbm_lat_c = (incremental != 0) ? 7 : 2 * ((block <= 2) ? 1 : $clog2(block)) + 1;
endfunction
// the argmin tree as the decision builds it (sbm_argmin HOP = 1, SPLIT = 1): one level per input doubling,
// a second register on each level above the lane groups, the first level in two clocks
function integer sbm_lat_argmin(input integer ndisp);
    integer lt;
    begin
        lt = (ndisp <= 2) ? 1 : $clog2(ndisp);
        sbm_lat_argmin = lt + ((lt > SBM_LG_LOG) ? lt - SBM_LG_LOG : 0) + 1;
    end
endfunction
function integer sbm_lat_d(input integer ndisp);          // sbm_decide
    sbm_lat_d = sbm_lat_argmin(ndisp) + SBM_LAT_DEC_REST;
endfunction
function integer sbm_lat_pipe(input integer incremental, input integer block, input integer ndisp);
    sbm_lat_pipe = SBM_LAT_W + sbm_lat_c(incremental, block) + sbm_lat_d(ndisp) + SBM_LAT_Z;
endfunction

// ---- enable copies of sbm_cost_inc (2 NG + 1): stages 1-3 of lane group g, the shared registers and
// the texture sum, stages 4-5 of lane group g
function integer sbm_en_cost_n(input integer ndisp);
    sbm_en_cost_n = 2 * sbm_ng(ndisp) + 1;
endfunction
function integer sbm_en_cost_front(input integer g);
    sbm_en_cost_front = g;
endfunction
function integer sbm_en_cost_shared(input integer ndisp);
    sbm_en_cost_shared = sbm_ng(ndisp);
endfunction
function integer sbm_en_cost_back(input integer ndisp, input integer g);
    sbm_en_cost_back = sbm_ng(ndisp) + 1 + g;
endfunction

// ---- enable copies of sbm_decide (3 NG + 4): the argmin tree's 2 NG (group g's lanes, then the nodes
// above the groups), two for the texture's delay line, one for the stages D0 .. D2d, one for the divider
// and the output, then one per group for its SAD delay line and uniqueness lanes
function integer sbm_en_dec_n(input integer ndisp);
    sbm_en_dec_n = 3 * sbm_ng(ndisp) + 4;
endfunction
function integer sbm_en_dec_tree_n(input integer ndisp);
    sbm_en_dec_tree_n = 2 * sbm_ng(ndisp);
endfunction
function integer sbm_en_dec_group(input integer g);
    sbm_en_dec_group = g;
endfunction
function integer sbm_en_dec_upper(input integer ndisp, input integer g);
    sbm_en_dec_upper = sbm_ng(ndisp) + g;
endfunction
function integer sbm_en_dec_tex(input integer ndisp);     // two copies from here
    sbm_en_dec_tex = 2 * sbm_ng(ndisp);
endfunction
function integer sbm_en_dec_ctl(input integer ndisp);
    sbm_en_dec_ctl = 2 * sbm_ng(ndisp) + 2;
endfunction
function integer sbm_en_dec_out(input integer ndisp);
    sbm_en_dec_out = 2 * sbm_ng(ndisp) + 3;
endfunction
function integer sbm_en_dec_uniq(input integer ndisp, input integer g);
    sbm_en_dec_uniq = 2 * sbm_ng(ndisp) + 4 + g;
endfunction

// ---- the core's enable leaves (en_v): four singles, the cost's, the decision's, then the delay lines
// that run beside the datapath (f*B: SBM_NFB copies, texture and uniqueness: SBM_NCF, the valid flag: SBM_NVL),
// the left-right check's (SBM_NLR) and the normalized prefilter's (SBM_NPF)
localparam integer SBM_EN_CORE = 0, SBM_EN_WIN = 1, SBM_EN_ROW = 2, SBM_EN_DEP = 3, SBM_EN_COST = 4;
localparam integer SBM_NFB = 8, SBM_NCF = 6, SBM_NVL = 4;
localparam integer SBM_NLR = 1;                            // sbm_lr_check's (LR_CHECK = 1)
localparam integer SBM_NPF = 1;                            // sbm_prefilter_norm's (PREFILTER = 2)
function integer sbm_en_dec(input integer ndisp);
    sbm_en_dec = SBM_EN_COST + sbm_en_cost_n(ndisp);
endfunction
function integer sbm_en_fb(input integer ndisp);
    sbm_en_fb = sbm_en_dec(ndisp) + sbm_en_dec_n(ndisp);
endfunction
function integer sbm_en_cfg(input integer ndisp);
    sbm_en_cfg = sbm_en_fb(ndisp) + SBM_NFB;
endfunction
function integer sbm_en_val(input integer ndisp);
    sbm_en_val = sbm_en_cfg(ndisp) + SBM_NCF;
endfunction
function integer sbm_en_lr(input integer ndisp);
    sbm_en_lr = sbm_en_val(ndisp) + SBM_NVL;
endfunction
function integer sbm_en_pf(input integer ndisp);
    sbm_en_pf = sbm_en_lr(ndisp) + SBM_NLR;
endfunction
function integer sbm_nen(input integer ndisp);
    sbm_nen = sbm_en_pf(ndisp) + SBM_NPF;
endfunction
// The lane group whose range of the enable tree's first level a leaf loads from, or -1 for the rest:
// the cost's two copies of each group, the decision's argmin groups and nodes above them, its uniqueness
// lanes.
function integer sbm_en_group(input integer ndisp, input integer i);
    integer ng, c, d;
    begin
        ng = sbm_ng(ndisp);
        c = i - SBM_EN_COST;
        d = i - sbm_en_dec(ndisp);
        sbm_en_group = -1;
        if (c >= 0 && c < ng)                       sbm_en_group = c;
        else if (c > ng && c < sbm_en_cost_n(ndisp)) sbm_en_group = c - ng - 1;
        else if (d >= 0 && d < 2 * ng)              sbm_en_group = d % ng;
        else if (d >= 2 * ng + 4 && d < sbm_en_dec_n(ndisp)) sbm_en_group = d - 2 * ng - 4;
    end
endfunction

// ---- the configuration word a frame carries: {left-right check, minDisparity, cap, texture, uniqueness, f*B}
localparam integer SBM_CFG_FB_LO   = 0,  SBM_CFG_FB_W   = 24;
localparam integer SBM_CFG_UNIQ_LO = 24, SBM_CFG_UNIQ_W = 8;
localparam integer SBM_CFG_TEX_LO  = 32, SBM_CFG_TEX_W  = 16;
localparam integer SBM_CFG_CAP_LO  = 48, SBM_CFG_CAP_W  = 6;
localparam integer SBM_CFG_MIND_LO = 54, SBM_CFG_MIND_W = 9;         // minDisparity (two's complement),
                                                                     // MIN_DISP_MIN .. MIN_DISP_MAX
localparam integer SBM_CFG_LRON_LO = 63, SBM_CFG_LRON_W = 1;         // the left-right check is on
localparam integer SBM_CFG_LRMAX_LO = 64, SBM_CFG_LRMAX_W = 8;       // its disp12MaxDiff, 0 .. 255
localparam integer SBM_CFG_W       = 72;

// ---- the obstacle records (sbm_obstacles, one 128-bit beat each; tb/records.py reads these): a band record
// per band, then the frame record (tlast). SBM_REC_KIND says which. Counts are zero-extended to 32 bits.
localparam integer SBM_REC_W = 128;
localparam integer SBM_REC_KIND_LO = 124, SBM_REC_KIND_W = 4;       // 0 = band, 1 = frame
localparam integer SBM_REC_KIND_BAND = 0, SBM_REC_KIND_FRAME = 1;
// band record
localparam integer SBM_REC_MIN_LO = 0,      SBM_REC_MIN_W = 16;      // the band's smallest counted depth
localparam integer SBM_REC_X_LO = 16,       SBM_REC_X_W = 16;        // the pixel that has it (FFFF: none)
localparam integer SBM_REC_Y_LO = 32,       SBM_REC_Y_W = 16;
localparam integer SBM_REC_NEAR_LO = 48,    SBM_REC_NEAR_W = 32;     // counted pixels with depth < near
localparam integer SBM_REC_BLOCKED_LO = 80, SBM_REC_BLOCKED_W = 1;   // NEAR >= max(min_pixels, 1)
localparam integer SBM_REC_HAS_LO = 81,     SBM_REC_HAS_W = 1;       // a pixel of the band counted
localparam integer SBM_REC_BAND_LO = 96,    SBM_REC_BAND_W = 16;
// frame record
localparam integer SBM_REC_FRAME_LO = 0,    SBM_REC_FRAME_W = 32;    // output frames since reset, from 0
localparam integer SBM_REC_COUNTED_LO = 32, SBM_REC_COUNTED_W = 32;  // pixels counted
localparam integer SBM_REC_NEAREST_LO = 64, SBM_REC_NEAREST_W = 16;  // the nearest band (FFFF: none)
localparam integer SBM_REC_QDISP_LO = 80,   SBM_REC_QDISP_W = 16;    // the query pixel's disparity (int16)
localparam integer SBM_REC_QDEPTH_LO = 96,  SBM_REC_QDEPTH_W = 16;   // its depth
localparam integer SBM_REC_QVALID_LO = 112, SBM_REC_QVALID_W = 1;    // inside the frame, depth > 0
/* verilator lint_on UNUSEDPARAM */

// ---- constant multipliers in LUT adders (sbm_const_mul, sbm_div_const): the canonical signed-digit form of
// m (digits -1, 0, +1, no two adjacent nonzero: at most ceil((bits + 1) / 2) nonzero), its k-th nonzero digit
// as 2 * position + (1 for -1, 0 for +1), -1 when m has no k-th digit; sbm_csd_n counts them
function integer sbm_csd(input [63:0] m, input integer k);
    reg [63:0] v;
    integer i, n;
    begin
        v = m; n = 0; sbm_csd = -1;
        for (i = 0; i < 64; i = i + 1) begin
            if (v[0]) begin
                if (n == k) sbm_csd = 2 * i + (v[1] ? 1 : 0);
                n = n + 1;
                if (v[1]) v = v + 1; else v = v - 1;   // digit -1 for ..11, +1 for ..01
            end
            v = v >> 1;
        end
    end
endfunction
function integer sbm_csd_n(input [63:0] m);
    integer k;
    begin
        sbm_csd_n = 0;
        for (k = 0; k < 64; k = k + 1) if (sbm_csd(m, k) >= 0) sbm_csd_n = k + 1;
    end
endfunction

// ---- parameter checks: `SBM_REQUIRE(label, condition, "message") inside a generate region stops the
// elaboration when the condition is false. Yosys and Verilator stop at elaboration ($error; Verilator
// builds take -Werror-USERERROR). Icarus 11 has no elaboration-time tasks: it stops at time 0 ($fatal).
`ifndef SBM_REQUIRE
`ifdef __ICARUS__
`define SBM_REQUIRE(label, cond, msg) if (!(cond)) begin : label initial $fatal(1, msg); end
`else
`define SBM_REQUIRE(label, cond, msg) if (!(cond)) begin : label $error(msg); end
`endif
`endif
