// sbm_cost: the SAD cost of every disparity, all in parallel, and the texture sum.
// Per enabled clock it takes one prefiltered column stack of each view (column c, BLOCK rows) and returns
//   sad[d] = sum over the BLOCK x BLOCK window ending at column c of |Lp(y, x) - Rp(y, x - d)|, d = 0..NDISP-1
//   tex    = sum over the same window of |Lp(y, x) - cap|
// The right view's last NDISP-1 column stacks are kept in a shift register; each disparity has BLOCK
// absolute differences, a registered column-sum adder tree and a registered tree over the last BLOCK
// column sums.
// Latency: sbm_lat_c(0, BLOCK) enabled clocks (sbm_pipeline.vh) (absolute differences registered, then the two
// trees). Throughput: one window per enabled clock.
`default_nettype none
module sbm_cost #(
    parameter integer NDISP = 64,
    parameter integer BLOCK = 9,
    parameter integer PW    = 7,
    parameter integer CW    = 11,   // column-sum width
    parameter integer SW    = 14,   // window-sum width
    parameter integer TW    = 13    // texture-sum width
) (
    input  wire                clk,
    input  wire                en,
    input  wire [BLOCK*PW-1:0] lp,
    input  wire [BLOCK*PW-1:0] rp,
    input  wire [5:0]          cap,
    output wire [NDISP*SW-1:0] sad,
    output wire [TW-1:0]       tex
);
    localparam integer TCW = $clog2(BLOCK * 63 + 1);   // texture column-sum width

    // Right-view column stacks c-1 .. c-(NDISP-1).
    reg [BLOCK*PW-1:0] rsr [1:NDISP-1];
    integer k;
    always @(posedge clk) if (en) begin
        rsr[1] <= rp;
        for (k = 2; k < NDISP; k = k + 1) rsr[k] <= rsr[k-1];
    end

    genvar d, j, t;
    generate
        for (d = 0; d < NDISP; d = d + 1) begin : g_disp
            wire [BLOCK*PW-1:0] rcol;
            if (d == 0) begin : g_d0
                assign rcol = rp;
            end else begin : g_dn
                assign rcol = rsr[d];
            end
            reg [BLOCK*PW-1:0] ad;
            for (j = 0; j < BLOCK; j = j + 1) begin : g_ad
                wire [PW-1:0] a = lp[j*PW +: PW];
                wire [PW-1:0] b = rcol[j*PW +: PW];
                always @(posedge clk) if (en) ad[j*PW +: PW] <= (a > b) ? a - b : b - a;
            end
            wire [CW-1:0] colsum;
            sbm_adder_tree #(.N(BLOCK), .IN_W(PW), .OUT_W(CW)) u_col (
                .clk(clk), .en(en), .in(ad), .sum(colsum));
            // The last BLOCK column sums, newest at index 0.
            wire [BLOCK*CW-1:0] taps;
            assign taps[0 +: CW] = colsum;
            for (t = 1; t < BLOCK; t = t + 1) begin : g_tap
                reg [CW-1:0] q;
                always @(posedge clk) if (en) q <= taps[(t-1)*CW +: CW];
                assign taps[t*CW +: CW] = q;
            end
            sbm_adder_tree #(.N(BLOCK), .IN_W(CW), .OUT_W(SW)) u_win (
                .clk(clk), .en(en), .in(taps), .sum(sad[d*SW +: SW]));
        end

        // Texture: |Lp - cap| over the same window.
        reg [BLOCK*6-1:0] td;
        for (j = 0; j < BLOCK; j = j + 1) begin : g_td
            wire [PW-1:0] a = lp[j*PW +: PW];
            wire [PW-1:0] c = {{(PW-6){1'b0}}, cap};
            /* verilator lint_off UNUSEDSIGNAL */
            wire [PW-1:0] diff = (a > c) ? a - c : c - a;   // <= cap <= 63 for xsobel (unused for none)
            /* verilator lint_on UNUSEDSIGNAL */
            always @(posedge clk) if (en) td[j*6 +: 6] <= diff[5:0];
        end
        wire [TCW-1:0] tcol;
        sbm_adder_tree #(.N(BLOCK), .IN_W(6), .OUT_W(TCW)) u_tcol (
            .clk(clk), .en(en), .in(td), .sum(tcol));
        wire [BLOCK*TCW-1:0] ttaps;
        assign ttaps[0 +: TCW] = tcol;
        for (t = 1; t < BLOCK; t = t + 1) begin : g_ttap
            reg [TCW-1:0] q;
            always @(posedge clk) if (en) q <= ttaps[(t-1)*TCW +: TCW];
            assign ttaps[t*TCW +: TCW] = q;
        end
        sbm_adder_tree #(.N(BLOCK), .IN_W(TCW), .OUT_W(TW)) u_twin (
            .clk(clk), .en(en), .in(ttaps), .sum(tex));
    endgenerate
endmodule
`default_nettype wire
