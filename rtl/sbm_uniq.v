// sbm_uniq: OpenCV StereoBM's uniqueness test after the winner is known: fail = some input d at least two
// indices from the winner (|d - idx| >= 2) has in[d] <= thr. The winner's neighbours are exempt.
// Each input is compared with the threshold in its own lane, so the winner search (sbm_argmin, FAR = 0)
// needs no far minimum: one compare of W + 2 bits per input here instead of six in every tree node.
// Stages (enabled clocks): U0 the winner's index copied per group of LG inputs (idx comes one enabled
// clock before in and thr); U1 the inputs, the threshold (a copy per group) and each lane's mask
// |d - idx| >= 2 registered; U2 each lane's compare and mask; U3 the OR of each group; U4 the OR of the
// groups. Latency: 4 enabled clocks from in and thr to fail (5 from idx); one result per enabled clock.
// en is NG + 1 copies of one enable (NG = ceil(N / LG)): en[g] for the lanes of group g, en[NG] for U4.
// thr is NT copies of one threshold (registers placed toward their groups): group g reads copy g * NT / NG.
`default_nettype none
module sbm_uniq #(
    parameter integer N  = 64,
    parameter integer W  = 14,     // input width
    parameter integer TW = 16,     // threshold width (> W)
    parameter integer IW = 6,      // >= clog2(N), >= 1
    parameter integer LG = 8,      // inputs per enable copy
    parameter integer NT = 1       // copies of the threshold, 1 .. ceil(N / LG)
) (
    input  wire                       clk,
    input  wire [(N + LG - 1) / LG:0] en,
    input  wire [IW-1:0]              idx,    // the winner, one enabled clock ahead of in and thr
    input  wire [N*W-1:0]             in,
    input  wire [NT*TW-1:0]           thr,
    output reg                        fail
);
    localparam integer NG = (N + LG - 1) / LG;
    wire [NG-1:0] any_g;
    genvar g, d;
    generate
        for (g = 0; g < NG; g = g + 1) begin : g_grp
            localparam integer D0 = g * LG;
            localparam integer NL = (N - D0 < LG) ? N - D0 : LG;
            wire e = en[g];
            reg [IW-1:0]   x0;         // U0
            reg [TW-1:0]   t1;         // U1
            wire [NL-1:0]  f2;         // U2: lane d fails
            reg            o3;         // U3
            (* keep *) always @(posedge clk) if (e) x0 <= idx;
            (* keep *) always @(posedge clk) if (e) t1 <= thr[(g * NT / NG) * TW +: TW];
            for (d = 0; d < NL; d = d + 1) begin : g_lane
                localparam integer DD = D0 + d;
                reg [W-1:0] s1;
                reg         m1, f;
                // |DD - idx| >= 2 as DD + 2 <= idx or idx + 2 <= DD, on IW + 2 bits
                localparam integer DDP2 = DD + 2;
                localparam [IW+1:0] DD_P2 = DDP2[IW+1:0];
                localparam [IW+1:0] DD_E  = DD[IW+1:0];
                localparam [IW+1:0] TWO   = 2;
                wire [IW+1:0] xe = {2'b00, x0};
                always @(posedge clk) if (e) begin
                    s1 <= in[DD*W +: W];
                    m1 <= (DD_P2 <= xe) || (xe + TWO <= DD_E);
                    f <= m1 && ({{(TW-W){1'b0}}, s1} <= t1);
                end
                assign f2[d] = f;
            end
            always @(posedge clk) if (e) o3 <= |f2;
            assign any_g[g] = o3;
        end
    endgenerate
    always @(posedge clk) if (en[NG]) fail <= |any_g;
endmodule
`default_nettype wire
