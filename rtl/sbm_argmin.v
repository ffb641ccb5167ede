// sbm_argmin: index and value of the minimum of N unsigned W-bit values, a registered binary tree.
// Ties go to the LARGEST index (OpenCV's StereoBM scans from the top and keeps the first strict minimum).
// The winner's neighbours come out with it (min_prev = in[idx-1], min_next = in[idx+1]; the winner's own
// value at either end), carried through the tree from the leaves instead of a wide multiplexer after it.
// Latency: LAT = max(1, clog2(N)) enabled clocks; one result per enabled clock.
`default_nettype none
module sbm_argmin #(
    parameter integer N  = 64,
    parameter integer W  = 14,
    parameter integer IW = 6    // >= clog2(N), >= 1
) (
    input  wire           clk,
    input  wire           en,
    input  wire [N*W-1:0] in,
    output wire [W-1:0]   min_val,
    output wire [IW-1:0]  min_idx,
    output wire [W-1:0]   min_prev,
    output wire [W-1:0]   min_next
);
    localparam integer LAT = (N <= 2) ? 1 : $clog2(N);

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

    localparam integer TOTAL = lvl_off(LAT + 1);
    wire [W-1:0]  val [0:TOTAL-1];
    wire [IW-1:0] idx [0:TOTAL-1];
    wire [W-1:0]  prv [0:TOTAL-1];
    wire [W-1:0]  nxt [0:TOTAL-1];

    genvar l, i;
    generate
        for (i = 0; i < N; i = i + 1) begin : g_in
            assign val[i] = in[i*W +: W];
            assign idx[i] = i[IW-1:0];
            assign prv[i] = in[((i > 0) ? i - 1 : 0)*W +: W];
            assign nxt[i] = in[((i < N - 1) ? i + 1 : N - 1)*W +: W];
        end
        for (l = 1; l <= LAT; l = l + 1) begin : g_lvl
            for (i = 0; i < lvl_n(l); i = i + 1) begin : g_node
                reg [W-1:0]  v, vp, vn;
                reg [IW-1:0] x;
                if (2 * i + 1 < lvl_n(l - 1)) begin : g_cmp
                    // The right operand holds the larger indices: it wins ties.
                    wire right = val[lvl_off(l-1) + 2*i + 1] <= val[lvl_off(l-1) + 2*i];
                    always @(posedge clk) if (en) begin
                        v <= right ? val[lvl_off(l-1) + 2*i + 1] : val[lvl_off(l-1) + 2*i];
                        x <= right ? idx[lvl_off(l-1) + 2*i + 1] : idx[lvl_off(l-1) + 2*i];
                        vp <= right ? prv[lvl_off(l-1) + 2*i + 1] : prv[lvl_off(l-1) + 2*i];
                        vn <= right ? nxt[lvl_off(l-1) + 2*i + 1] : nxt[lvl_off(l-1) + 2*i];
                    end
                end else begin : g_pass
                    always @(posedge clk) if (en) begin
                        v <= val[lvl_off(l-1) + 2*i];
                        x <= idx[lvl_off(l-1) + 2*i];
                        vp <= prv[lvl_off(l-1) + 2*i];
                        vn <= nxt[lvl_off(l-1) + 2*i];
                    end
                end
                assign val[lvl_off(l) + i] = v;
                assign idx[lvl_off(l) + i] = x;
                assign prv[lvl_off(l) + i] = vp;
                assign nxt[lvl_off(l) + i] = vn;
            end
        end
    endgenerate
    assign min_val = val[lvl_off(LAT)];
    assign min_idx = idx[lvl_off(LAT)];
    assign min_prev = prv[lvl_off(LAT)];
    assign min_next = nxt[lvl_off(LAT)];
endmodule
`default_nettype wire
