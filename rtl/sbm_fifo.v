// sbm_fifo: synchronous first-word-fall-through FIFO (rd_data is the head while !empty; rd_en pops).
// Writes when full and reads when empty are ignored. count, empty and full are registered: empty and full
// are computed for the next clock from count and this clock's pushes and pops, so a pop decided from
// `empty` does not go through a comparator of count first.
`default_nettype none
module sbm_fifo #(
    parameter integer WIDTH = 16,
    parameter integer DEPTH = 32,       // a power of two, >= 2
    parameter integer AW    = 5         // log2(DEPTH)
) (
    input  wire             clk,
    input  wire             rst,
    input  wire             wr_en,
    input  wire [WIDTH-1:0] wr_data,
    input  wire             rd_en,
    output wire [WIDTH-1:0] rd_data,
    output reg              empty,
    output reg              full,
    output reg  [AW:0]      count
`ifdef SBM_FORMAL_PORTS
    // formal only: the pointers and the entry after the head, for the invariants of a module that contains
    // this one (sbm_output)
    , output wire [AW-1:0]    f_wp
    , output wire [AW-1:0]    f_rp
    , output wire [WIDTH-1:0] f_next
`endif
);
    reg [WIDTH-1:0] mem [0:DEPTH-1];
    reg [AW-1:0] wp, rp;
`ifdef SBM_FORMAL_PORTS
    assign f_wp = wp;
    assign f_rp = rp;
    wire [AW-1:0] f_rp1 = rp + 1'b1;
    assign f_next = mem[f_rp1];
`endif
    wire do_wr = wr_en && !full;
    wire do_rd = rd_en && !empty;
    // count == 1 and count == DEPTH - 1 from the register alone, beside the push and pop decisions.
    wire one      = (count == {{AW{1'b0}}, 1'b1});
    wire all_but1 = (count == DEPTH[AW:0] - 1'b1);
    assign rd_data = mem[rp];
    integer k;
    initial for (k = 0; k < DEPTH; k = k + 1) mem[k] = {WIDTH{1'b0}};
    always @(posedge clk) begin
        if (do_wr) mem[wp] <= wr_data;
        if (rst) begin
            wp <= 0; rp <= 0; count <= 0; empty <= 1'b1; full <= 1'b0;
        end else begin
            if (do_wr) wp <= wp + 1'b1;
            if (do_rd) rp <= rp + 1'b1;
            count <= count + {{AW{1'b0}}, do_wr} - {{AW{1'b0}}, do_rd};
            if (do_wr != do_rd) begin
                empty <= do_rd && one;
                full  <= do_wr && all_but1;
            end
        end
    end

`ifdef VERILATOR
    // Functional cover points for make coverage (Verilator --coverage-user): full, a push refused when
    // full, a pop and a push in one clock.
    cover property (@(posedge clk) !rst && full);
    cover property (@(posedge clk) !rst && full && wr_en && !rd_en);
    cover property (@(posedge clk) !rst && do_wr && do_rd);
`endif

`ifdef FORMAL
    // Properties (tb/formal/sbm_fifo.sby, proved by k-induction): the flags and count agree with the
    // pointers, nothing is written when full or read when empty, and one tracked entry, chosen by the
    // solver among all writes, comes out unchanged after exactly the entries written before it (no entry
    // lost, duplicated or reordered).
    reg f_past_valid = 1'b0;
    always @(posedge clk) f_past_valid <= 1'b1;
    always @(*) if (!f_past_valid) assume(rst);

    wire [AW-1:0] f_fill = wp - rp;
    always @(*) if (f_past_valid && !rst) begin
        assert(count <= DEPTH);
        assert(f_fill == count[AW-1:0]);
        assert(empty == (count == 0));
        assert(full  == (count == DEPTH));
    end
    always @(posedge clk) if (f_past_valid && !$past(rst)) begin
        if ($past(full && wr_en && !rd_en))  assert(wp == $past(wp));     // no overflow
        if ($past(empty && rd_en))           assert(rp == $past(rp));     // no underflow
    end

    (* anyseq *) wire f_pick;          // the solver picks the write to track
    reg              f_tracking;
    reg [WIDTH-1:0]  f_data;
    reg [AW:0]       f_ahead;         // entries in front of the tracked one
    always @(posedge clk) begin
        if (rst) f_tracking <= 1'b0;
        else if (f_tracking && do_rd && f_ahead == 0) f_tracking <= 1'b0;
        else if (!f_tracking && do_wr && f_pick) begin
            f_tracking <= 1'b1;
            f_data     <= wr_data;
            f_ahead    <= count - {{AW{1'b0}}, do_rd};
        end
        if (f_tracking && do_rd && f_ahead != 0) f_ahead <= f_ahead - 1'b1;
    end
    always @(*) if (f_past_valid && !rst && f_tracking) begin
        assert(f_ahead < count);
        assert(mem[rp + f_ahead[AW-1:0]] == f_data);
        if (f_ahead == 0) assert(rd_data == f_data);
    end

    // Not vacuous: the antecedents of the overflow and underflow checks, an entry tracked behind
    // DEPTH - 1 others, and a tracked entry read out.
    always @(posedge clk) if (f_past_valid && !rst) begin
        cover(full && wr_en && !rd_en);
        cover(empty && rd_en);
        cover(f_tracking && f_ahead == DEPTH - 1);
        cover($past(f_tracking && f_ahead != 0) && f_tracking && f_ahead == 0 && do_rd);
    end
`endif
endmodule
`default_nettype wire
