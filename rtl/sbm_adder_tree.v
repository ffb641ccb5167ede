// sbm_adder_tree: sum of N unsigned IN_W-bit values, a registered binary tree.
// Latency: LAT = max(1, clog2(N)) enabled clocks; throughput one sum per enabled clock.
`default_nettype none
module sbm_adder_tree #(
    parameter integer N     = 9,
    parameter integer IN_W  = 8,
    parameter integer OUT_W = 12   // > IN_W; wide enough for N * (2**IN_W - 1)
) (
    input  wire              clk,
    input  wire              en,
    input  wire [N*IN_W-1:0] in,
    output wire [OUT_W-1:0]  sum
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
    wire [OUT_W-1:0] node [0:TOTAL-1];

    genvar l, i;
    generate
        for (i = 0; i < N; i = i + 1) begin : g_in
            assign node[i] = {{(OUT_W - IN_W){1'b0}}, in[i*IN_W +: IN_W]};
        end
        for (l = 1; l <= LAT; l = l + 1) begin : g_lvl
            for (i = 0; i < lvl_n(l); i = i + 1) begin : g_node
                reg [OUT_W-1:0] q;
                if (2 * i + 1 < lvl_n(l - 1)) begin : g_add
                    always @(posedge clk) if (en) q <= node[lvl_off(l-1) + 2*i] + node[lvl_off(l-1) + 2*i + 1];
                end else begin : g_pass
                    always @(posedge clk) if (en) q <= node[lvl_off(l-1) + 2*i];
                end
                assign node[lvl_off(l) + i] = q;
            end
        end
    endgenerate
    assign sum = node[lvl_off(LAT)];
endmodule
`default_nettype wire
