// sbm_output: the output raster. For every frame descriptor (width W, height H, first valid column X0, the
// column X1 past the last valid one, invalid word) it emits exactly W x H beats in raster order on an
// AXI4-Stream video port (tuser = start of frame, tlast = end of line, teof = end of frame): pixels inside
// OpenCV's valid region [X0, X1) x [R, H-R) (in the core X0 = max(0, maxD) + R, X1 = min(W - R, W + minD))
// are taken in order from the result FIFO, all others are
// the frame's invalid word, emitted as soon as the port is ready (so the bottom border rows never wait for
// more input). One beat per clock. The port is an sbm_skid register
// slice: outputs and m_tready are registered, so m_tready reaches no FIFO or counter logic. The result
// FIFO is read through another one (two more entries of buffering, one clock more latency). What the
// emit decision needs of the position (inside the valid region, last column, first beat) is registered,
// one step ahead, so that a beat's emit depends on flip-flops and one LUT.
`default_nettype none
module sbm_output #(
    parameter integer DIM_W = 12,
    parameter integer BLOCK = 9,
    parameter integer DW    = 16,
    parameter integer DESC_DEPTH = 2      // frame descriptors buffered (a power of two, >= 2)
) (
    input  wire             clk,
    input  wire             rst,
    input  wire             desc_push,
    input  wire [DIM_W-1:0] desc_w,
    input  wire [DIM_W-1:0] desc_h,
    input  wire [DIM_W-1:0] desc_x0,    // the frame's first valid column, >= 1
    input  wire [DIM_W-1:0] desc_x1,    // the column past its last valid one (X1 <= X0: none valid)
    input  wire [DW-1:0]    desc_inv,   // the frame's word outside the valid region
    output reg              desc_pop,   // a descriptor left the FIFO a clock ago (the input side counts)
    input  wire [DW-1:0]    res_data,
    input  wire             res_empty,
    output wire             res_pop,
    output wire [DW-1:0]    m_tdata,
    output wire             m_tvalid,
    input  wire             m_tready,
    output wire             m_tuser,
    output wire             m_tlast,
    output wire             m_teof,     // with the frame's last beat (last line, last column)
    output wire             busy
);
    localparam integer R  = BLOCK / 2;
    localparam [DIM_W:0] R_E  = R[DIM_W:0];
    localparam [DIM_W:0] TWO_E = 2;
    localparam integer RM1  = (R > 0) ? R - 1 : 0;
    localparam [DIM_W:0] RM1_E  = RM1[DIM_W:0];
    // A descriptor is stored as the raster's per-frame bounds, computed from W, H, X0 and X1 as it is
    // pushed, so that the FIFO's read (a LUT RAM, the read pointer driving its address) goes straight to
    // the bound registers at the pop, through no adder: {invalid word, X1 - 1, X0 - 1, H - R - 1, H - 2,
    // W - 2, H == 1, W == 1}, the bounds DIM_W + 1 bits each.
    localparam integer EW = DIM_W + 1;
    localparam integer QW = DW + 5 * EW + 2;
    function [QW-1:0] desc_word(input [DW-1:0] inv, input [DIM_W-1:0] x1, input [DIM_W-1:0] x0,
                                input [DIM_W-1:0] h, input [DIM_W-1:0] w);
        reg [EW-1:0] w_e, h_e, x0_e, x1_e;
        begin
            w_e = {1'b0, w}; h_e = {1'b0, h}; x0_e = {1'b0, x0}; x1_e = {1'b0, x1};
            desc_word = {inv, x1_e - 1'b1, x0_e - 1'b1, h_e - R_E - 1'b1, h_e - TWO_E, w_e - TWO_E,
                         h_e == 1, w_e == 1};
        end
    endfunction

    wire [QW-1:0]      desc_q;
    wire               desc_empty;
    localparam integer DAW = (DESC_DEPTH > 2) ? $clog2(DESC_DEPTH) : 1;
    /* verilator lint_off UNUSEDSIGNAL */
    wire [DAW:0]       desc_count;   // not needed: the input side never pushes into a full FIFO
    wire               desc_full;
    /* verilator lint_on UNUSEDSIGNAL */
    reg                active;
    wire               desc_take = !active && !desc_empty;
    // registered for the input side, so that `active` and the FIFO's flags drive no route to it
    always @(posedge clk) desc_pop <= !rst && desc_take;
`ifdef SBM_FORMAL_PORTS
    wire [DAW-1:0]     f_desc_wp, f_desc_rp;
    wire [QW-1:0]      f_desc_next;
    wire               f_rs_skid_valid, f_pt_skid_valid, f_rs_valid_ce, f_pt_valid_ce, f_rs_rdy, f_pt_rdy;
    wire [DW-1:0]      f_rs_skid_data;
    wire [DW+2:0]      f_pt_skid_data;
`endif
    sbm_fifo #(.WIDTH(QW), .DEPTH(DESC_DEPTH), .AW(DAW)) u_desc (
        .clk(clk), .rst(rst),
        .wr_en(desc_push), .wr_data(desc_word(desc_inv, desc_x1, desc_x0, desc_h, desc_w)),
        .rd_en(desc_take), .rd_data(desc_q),
        .empty(desc_empty), .full(desc_full), .count(desc_count)
`ifdef SBM_FORMAL_PORTS
        , .f_wp(f_desc_wp), .f_rp(f_desc_rp), .f_next(f_desc_next)
`endif
    );

    // Whether (xo, yo) is inside the valid region, kept as two registered flags (column, row) that are
    // computed for the next position from per-frame bounds, so the FIFO pop waits for no adder. With
    // n = xo + 1: n >= X0 and n < X1  <=>  xo >= X0 - 1 and xo < X1 - 1 (rows: n + R < oh, alike).
    reg [DIM_W-1:0] xo, yo;
    reg [DIM_W:0]   ow_lm1, oh_lm1, ow_lim, oh_lim;     // width - 2, height - 2, X1 - 1, height - R - 1
    reg [DIM_W:0]   ox_lo;                              // X0 - 1
    reg [DW-1:0]    o_inv;                              // the frame's invalid word
    reg             yin;
    reg             last_y;          // yo is the last row (a register set with yo: no compare on the emit path)
    // The position's flags for the emit logic: inside the valid region (two copies: one for the emit
    // decision, one for the data multiplexer, each placed beside its loads; `keep` on their blocks stops
    // the synthesis merging them), last column, first beat of the frame.
    reg             in_e, in_m;
    reg             last_x, first;
    wire [DIM_W:0]  xo_e = {1'b0, xo}, yo_e = {1'b0, yo};
    wire x_lo_ok = (xo_e >= ox_lo);
    wire y_lo_ok;                   // the row's lower bound; constant true when it is 0
    generate
        if (RM1 == 0) begin : g_y0
            assign y_lo_ok = 1'b1;
        end else begin : g_y
            assign y_lo_ok = (yo_e >= RM1_E);
        end
    endgenerate
    wire xin_next = x_lo_ok && ($signed(xo_e) < $signed(ow_lim));
    wire yin_next = y_lo_ok && ($signed(yo_e) < $signed(oh_lim));
    wire next_last_x = (xo_e == ow_lm1);      // the next column is the last
    wire next_last_y = (yo_e == oh_lm1);      // the next row is the last

    // The result FIFO's head through a register slice, so that the FIFO's pop (and its count, empty and
    // full) depends only on the slice's registered ready, and the raster's emit only on the slice.
    wire          rs_ready, rs_valid;
    wire [DW-1:0] rs_data;
    wire          rs_pop;
    assign res_pop = rs_ready && !res_empty;
    sbm_skid #(.W(DW)) u_res_slice (
        .clk(clk), .rst(rst),
        .s_data(res_data), .s_valid(!res_empty), .s_ready(rs_ready),
        .m_data(rs_data), .m_valid(rs_valid), .m_ready(rs_pop)
`ifdef SBM_FORMAL_PORTS
        , .f_skid_valid(f_rs_skid_valid), .f_skid_data(f_rs_skid_data), .f_valid_ce(f_rs_valid_ce), .f_rdy(f_rs_rdy)
`endif
    );

    wire          sk_ready;
    wire          emit = active && sk_ready && (!in_e || rs_valid);
    assign rs_pop = emit && in_e;
    assign busy    = active || !desc_empty || m_tvalid;    // m_tvalid: beats still held by the port

    // the head descriptor's fields (desc_word)
    wire           dq_w1 = desc_q[0], dq_h1 = desc_q[1];
    wire [EW-1:0]  dq_wm2 = desc_q[2+:EW], dq_hm2 = desc_q[2+EW+:EW], dq_hlim = desc_q[2+2*EW+:EW];
    wire [EW-1:0]  dq_x0m1 = desc_q[2+3*EW+:EW], dq_x1m1 = desc_q[2+4*EW+:EW];
    wire [DW-1:0]  dq_inv = desc_q[2+5*EW+:DW];
    always @(posedge clk) begin
        if (rst) begin
            active <= 1'b0;
            xo <= 0; yo <= 0; yin <= 1'b0;
            last_x <= 1'b0; first <= 1'b0; last_y <= 1'b0;
            ow_lm1 <= 0; oh_lm1 <= 0; ow_lim <= 0; oh_lim <= 0; ox_lo <= 0;
        end else begin
            if (desc_take) begin
                active <= 1'b1; xo <= 0; yo <= 0;
                yin <= 1'b0;                              // column 0 < X0 and row 0 < R
                first <= 1'b1;
                last_x <= dq_w1;
                last_y <= dq_h1;
                ow_lm1  <= dq_wm2;     oh_lm1  <= dq_hm2;
                ow_lim  <= dq_x1m1;    oh_lim  <= dq_hlim;
                ox_lo   <= dq_x0m1;
            end
            if (emit) begin
                first <= 1'b0;
                if (last_x) begin
                    xo <= 0;
                    yo <= yo + 1'b1;
                    yin <= yin_next;
                    last_y <= next_last_y;
                    last_x <= (ow_lm1 == {(DIM_W + 1){1'b1}});   // width 1
                    if (last_y) active <= 1'b0;
                end else begin
                    xo <= xo + 1'b1;
                    last_x <= next_last_x;
                end
            end
        end
    end

    // the invalid word: data only, loaded with the frame (no reset)
    always @(posedge clk) if (desc_take) o_inv <= dq_inv;

    // inside at the next position: column 0 (after the last column, or at a frame's start) never is
    wire in_nxt = rst ? 1'b0 : emit ? (!last_x && xin_next && yin) : desc_take ? 1'b0 : in_e;
    (* keep *) always @(posedge clk) in_e <= in_nxt;
    (* keep *) always @(posedge clk) in_m <= in_nxt;

    // tdata, tuser (start of frame), tlast (end of line), teof (end of frame)
    sbm_skid #(.W(DW + 3)) u_port (
        .clk(clk), .rst(rst),
        .s_data({in_m ? rs_data : o_inv, first, last_x, last_x && last_y}), .s_valid(emit),
        .s_ready(sk_ready),
        .m_data({m_tdata, m_tuser, m_tlast, m_teof}), .m_valid(m_tvalid), .m_ready(m_tready)
`ifdef SBM_FORMAL_PORTS
        , .f_skid_valid(f_pt_skid_valid), .f_skid_data(f_pt_skid_data), .f_valid_ce(f_pt_valid_ce), .f_rdy(f_pt_rdy)
`endif
    );

`ifdef VERILATOR
    // Functional cover points for make coverage (Verilator --coverage-user): the port stalled on the
    // frame's first beat, inside a line and on the frame's last beat; a descriptor waiting behind a frame.
    cover property (@(posedge clk) !rst && m_tvalid && !m_tready && m_tuser);
    cover property (@(posedge clk) !rst && m_tvalid && !m_tready && !m_tlast);
    cover property (@(posedge clk) !rst && m_tvalid && !m_tready && m_teof);
    cover property (@(posedge clk) !rst && active && !desc_empty);
`endif

`ifdef FORMAL
    // Properties (tb/formal/sbm_output.sby). The environment: frames of one size f_w x f_h, chosen by the
    // solver; descriptors pushed only while the FIFO has room (as the input side does, counting desc_pop);
    // results that arrive at any time, each carrying its own index; any m_tready. Then the port obeys
    // AXI4-Stream (a beat not taken stays, unchanged), every frame is exactly f_w x f_h beats in raster
    // order with tuser on the first, tlast on each line's last and teof on the frame's last, the beats
    // inside the valid region carry the results in order (none lost, repeated or reordered), the others
    // INVALID, and no beat leaves without a descriptor for it.
    reg f_past_valid = 1'b0;
    always @(posedge clk) f_past_valid <= 1'b1;
    always @(*) if (!f_past_valid) assume(rst);

    (* anyconst *) wire [DIM_W-1:0] f_w, f_h, f_x0, f_x1;
    (* anyconst *) wire [DW-1:0] f_inv;
    always @(*) begin
        assume(f_w >= 1 && f_h >= 1 && f_x0 >= 1);
        if (desc_push) assume(desc_w == f_w && desc_h == f_h && desc_x0 == f_x0 && desc_x1 == f_x1 &&
                              desc_inv == f_inv);
    end
    reg [2:0] f_desc;                 // descriptors pushed and not yet popped (as the input side counts)
    reg [2:0] f_frames;               // frames announced and not yet delivered to the port's reader
    reg [DW-1:0] f_res_in, f_res_out; // results popped from the FIFO; results delivered at the port
    wire f_beat = m_tvalid && m_tready;
    always @(posedge clk) begin
        if (rst) begin
            f_desc <= 0; f_frames <= 0; f_res_in <= 0; f_res_out <= 0;
        end else begin
            f_desc   <= f_desc + desc_push - desc_pop;
            f_frames <= f_frames + desc_push - (f_beat && m_teof);
            if (res_pop) f_res_in <= f_res_in + 1'b1;
            if (f_beat && in_region(f_x, f_y)) f_res_out <= f_res_out + 1'b1;
        end
    end
    always @(*) begin
        if (f_desc >= DESC_DEPTH) assume(!desc_push);
        if (!res_empty) assume(res_data == f_res_in);
    end

    reg [DIM_W-1:0] f_x, f_y;         // position of the next beat the reader takes
    always @(posedge clk) begin
        if (rst) begin
            f_x <= 0; f_y <= 0;
        end else if (f_beat) begin
            f_x <= (f_x == f_w - 1) ? 0 : f_x + 1'b1;
            if (f_x == f_w - 1) f_y <= (f_y == f_h - 1) ? 0 : f_y + 1'b1;
        end
    end
    function in_region(input [DIM_W-1:0] x, input [DIM_W-1:0] y);
        in_region = ({1'b0, x} >= {1'b0, f_x0}) && ({1'b0, x} < {1'b0, f_x1}) &&
                    ({1'b0, y} >= R)  && ({1'b0, y} + R < {1'b0, f_h});
    endfunction

    always @(posedge clk) if (f_past_valid && !$past(rst) && !rst) begin
        if ($past(m_tvalid && !m_tready)) begin
            assert(m_tvalid);
            assert({m_tdata, m_tuser, m_tlast, m_teof} == $past({m_tdata, m_tuser, m_tlast, m_teof}));
        end
    end
    always @(*) if (f_past_valid && !rst) begin
        assert(f_desc <= DESC_DEPTH);
        assert(f_frames <= DESC_DEPTH + 3);                       // queued, active, two in the port
        if (f_frames == 0) assert(!m_tvalid);                     // nothing without a descriptor
        if (m_tvalid) begin
            assert(m_tuser == (f_x == 0 && f_y == 0));
            assert(m_tlast == (f_x == f_w - 1));
            assert(m_teof  == (f_x == f_w - 1 && f_y == f_h - 1));
            if (in_region(f_x, f_y)) assert(m_tdata == f_res_out);
            else                     assert(m_tdata == f_inv);
        end
    end

`ifdef SBM_FORMAL_PORTS
    // Invariants for k-induction (tb/formal/sbm_output.sby, task prove): they tie the raster's registers,
    // the descriptor FIFO and the two register slices (seen through their formal-only ports) to the
    // reader's position, so that no unreachable state is left to the induction. Beat positions count in
    // raster order, p = y * f_w + x, in a frame of f_n = f_w * f_h beats.
    localparam integer PW = 2 * DIM_W + 2;
    wire [PW-1:0] f_n    = f_w * f_h;
    wire [PW-1:0] f_head = f_y * f_w + f_x;                       // the port's head beat (the reader's next)
    wire [1:0]    f_np   = {1'b0, m_tvalid} + {1'b0, f_pt_skid_valid};   // beats in the port
    wire [PW-1:0] f_nxt  = (f_head + 1 == f_n) ? 0 : f_head + 1;  // the beat after the head
    wire [PW-1:0] f_tail = f_head + f_np;                          // where the raster stands, unwrapped
    wire [PW-1:0] f_rast = yo * f_w + xo;
    wire [DIM_W-1:0] f_nx = (f_nxt % f_w), f_ny = (f_nxt / f_w);
    wire f_head_in = in_region(f_x, f_y), f_nxt_in = in_region(f_nx, f_ny);
    wire [1:0] f_teofs = {1'b0, m_tvalid && m_teof} + {1'b0, f_pt_skid_valid && f_pt_skid_data[0]};
    wire [1:0] f_nr = {1'b0, rs_valid} + {1'b0, f_rs_skid_valid};      // results in the result slice
    wire [1:0] f_nin = {1'b0, m_tvalid && f_head_in} + {1'b0, f_pt_skid_valid && f_nxt_in};
    wire [DIM_W:0] f_wm2 = {1'b0, f_w} - TWO_E, f_hm2 = {1'b0, f_h} - TWO_E;     // as the raster computes them
    wire [DIM_W:0] f_wlim = {1'b0, f_x1} - 1'b1, f_hlim = {1'b0, f_h} - R_E - 1'b1;
    reg f_rst_last = 1'b1;                                         // the clock after a reset
    always @(posedge clk) f_rst_last <= rst;
    always @(*) if (f_past_valid && !rst) begin
        // the descriptor FIFO: pointers, flags, and every entry it holds is the frame size
        assert(desc_count <= DESC_DEPTH);
        assert(f_desc_wp == f_desc_rp + desc_count[DAW-1:0]);
        assert(desc_empty == (desc_count == 0));
        assert(desc_full == (desc_count == DESC_DEPTH));
        if (desc_count >= 1) assert(desc_q == desc_word(f_inv, f_x1, f_x0, f_h, f_w));
        if (desc_count >= 2) assert(f_desc_next == desc_word(f_inv, f_x1, f_x0, f_h, f_w));
        assert(f_desc == desc_count + desc_pop);
        assert(f_frames == desc_count + active + f_teofs);
        // the slices: the skid register is used only behind a full output register, and ready follows it
        if (f_pt_skid_valid) assert(m_tvalid && !sk_ready);
        if (f_rs_skid_valid) assert(rs_valid && !rs_ready);
        if (!f_rst_last) assert(sk_ready == !f_pt_skid_valid && rs_ready == !f_rs_skid_valid);
        assert(f_pt_valid_ce == m_tvalid && f_rs_valid_ce == rs_valid);   // each output enable's copy
        assert(f_pt_rdy == sk_ready && f_rs_rdy == rs_ready);             // each accept's copy
        // the port's beats are the reader's next ones, in order; the raster stands right after them
        assert(f_x < f_w && f_y < f_h);
        if (f_pt_skid_valid)
            assert(f_pt_skid_data == {f_nxt_in ? f_res_out + {{(DW-1){1'b0}}, f_head_in} : f_inv,
                                      f_nxt == 0, f_nx == f_w - 1, f_nxt == f_n - 1});
        if (active) begin
            assert(xo < f_w && yo < f_h);
            assert(f_rast == f_tail % f_n);
            assert(last_x == (xo == f_w - 1) && last_y == (yo == f_h - 1) && first == (xo == 0 && yo == 0));
            assert(in_e == in_region(xo, yo) && in_m == in_e);
            assert(yin == (({1'b0, yo} >= R) && ({1'b0, yo} + R < {1'b0, f_h})));
            assert(ow_lm1 == f_wm2 && oh_lm1 == f_hm2 && ow_lim == f_wlim && oh_lim == f_hlim);
            assert(ox_lo == {1'b0, f_x0} - 1'b1 && o_inv == f_inv);
        end else begin
            assert(f_tail == 0 || f_tail == f_n || (f_tail == 2 * f_n && f_n == 1));
            assert(!in_e && !in_m);
        end
        // the results: the slice holds the next ones after those in the port, in order
        if (rs_valid) assert(rs_data == f_res_in - f_nr);
        if (f_rs_skid_valid) assert(f_rs_skid_data == f_res_in - 1'b1);
        assert(f_res_out + f_nin == f_res_in - f_nr);
    end
`endif

    // Not vacuous: a frame with a valid pixel delivered, a stalled beat, two frames back to back.
    reg [1:0] f_eofs;
    always @(posedge clk) if (rst) f_eofs <= 0; else if (f_beat && m_teof && f_eofs != 2'd3) f_eofs <= f_eofs + 1'b1;
    always @(posedge clk) if (f_past_valid && !rst) begin
        cover(f_beat && m_teof && f_res_out != 0);
        cover($past(m_tvalid && !m_tready) && m_tvalid && in_region(f_x, f_y));
        cover(f_eofs == 2'd2 && f_w == 2 && f_h == 2);
    end
`endif
endmodule
`default_nettype wire
