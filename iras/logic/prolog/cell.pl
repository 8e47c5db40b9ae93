:- module(cell,
          [ cell_tool/2,               % ?Tool, ?Kind
            cell_fixture/2,            % ?Fixture, ?Kind
            cell_area/3,               % ?Area, ?Purpose, ?Capacity
            area_slot/2,               % ?Area, ?Slot
            rack_slot/3,               % ?Rack, ?Slot, ?Tool
            cell_part/2,               % ?Instance, ?Model
            initial_fact/1,            % ?Fact
            approach_distance/2,       % ?Motion, ?Metres
            cell_signature/1,          % -Signature
            forget_cell_database/0     %
          ]).

/** <module> Static knowledge of the IRAS work cell

The part of the paper's Database (Fig. 4) that does not change while the
robot works: the tools the cell owns and where they are kept, the fixtures
on the table, the storage and regrasp areas and how many parts each can
hold. It is the cell as the *task planner* sees it: names and capacities,
no geometry (the geometry of the same cell is in `iras/data/cell.json`,
read by the geometry layer).

Areas are divided into slots, one part per slot, so that a capacity is a
set of `slot_free(Area, Slot)` facts that putdown consumes and pickup
frees again; two parts put down in the same area are then kept apart by a
non-codesignation constraint on their slot variables.

initial_fact/1 lists what is known about the cell before anything is
sensed: the gripper is open and empty, every fixture is free, every area
slot is free and every rack tool is in its rack slot. Nothing is known
about the parts: their poses are never given, the planner inserts locate
actions for them.

A user's rule file may add clauses to the dynamic, multifile predicates
below (a new tool in the rack, a second fixture) and the planner uses them.
*/

:- dynamic cell_tool/2, cell_fixture/2, cell_area/3, rack_slot/3, cell_part/2.
:- multifile cell_tool/2, cell_fixture/2, cell_area/3, rack_slot/3, cell_part/2.

:- use_module(library(lists), [member/2, numlist/3, append/2]).
:- use_module(bridge, [iras_call/3]).

:- dynamic cell_db_memo/2.
:- use_module(library(apply), [maplist/3]).

%!  cell_tool(?Tool:atom, ?Kind:atom) is nondet.
%
%   Tool is a tool of the cell of kind Kind. The parallel-jaw gripper is
%   the one mounted on the arm; the others wait in the tool rack.
%
%   ```
%   ?- cell_tool(parallel_jaw, K).
%   K = gripper.
%   ```
cell_tool(parallel_jaw, gripper).
cell_tool(gripper_camera, camera).
cell_tool(overhead_camera, camera).
cell_tool(screwdriver, driver).

%!  cell_fixture(?Fixture:atom, ?Kind:atom) is nondet.
%
%   Fixture is a fixture on the table; the cell has the pneumatic clamp of
%   the paper (a stationary parallel-jaw gripper).
%
%   ```
%   ?- cell_fixture(F, K).
%   F = clamp, K = parallel_jaw_clamp.
%   ```
cell_fixture(clamp, parallel_jaw_clamp).

%!  cell_area(?Area:atom, ?Purpose:atom, ?Capacity:nonneg) is nondet.
%
%   Area is a region of the table reserved for Purpose (`regrasp`:
%   free space to put a part down and pick it up again, Sec. VIII;
%   `storage`: where finished assemblies and spare parts are kept), holding
%   at most Capacity parts at once.
%
%   ```
%   ?- cell_area(regrasp_area, P, C).
%   P = regrasp, C = 2.
%   ```
cell_area(Area, Purpose, Capacity) :-
    cell_db(areas, Rows),
    member([Area, Purpose, Capacity], Rows).

%!  area_slot(?Area:atom, ?Slot:atom) is nondet.
%
%   Slot is one of the Capacity places of Area, named `Area_sN`.
%
%   ```
%   ?- findall(S, area_slot(regrasp_area, S), Ss).
%   Ss = [regrasp_area_s1, regrasp_area_s2].
%   ```
area_slot(Area, Slot) :-
    cell_area(Area, _, Capacity),
    Capacity > 0,
    numlist(1, Capacity, Ns),
    member(N, Ns),
    format(atom(Slot), "~w_s~w", [Area, N]).

%!  rack_slot(?Rack:atom, ?Slot:atom, ?Tool:atom) is nondet.
%
%   Tool is kept in Slot of the tool rack Rack.
%
%   ```
%   ?- rack_slot(tool_rack, S, screwdriver).
%   S = rack_s1.
%   ```
rack_slot(tool_rack, rack_s1, screwdriver).

%!  cell_part(?Instance:atom, ?Model:atom) is nondet.
%
%   Instance is a part the cell may be asked to assemble, of the geometric
%   model Model (`iras/data/parts/Model.json`). A part named by its model
%   (`peg`, `block`, `block2`) needs no entry. The two-hole goal uses the
%   pegs `peg_a`, `peg_b` (model `peg2`) in `block2`; the k-peg family uses
%   six pegs `peg_1` .. `peg_6` (model `peg6`) and the six-hole block
%   `block_kh` (model `block6`).
%
%   ```
%   ?- cell_part(peg_3, M).
%   M = peg6.
%   ```
cell_part(Instance, Model) :-
    cell_db(instances, Rows),
    member([Instance, Model], Rows).

%!  approach_distance(?Motion:atom, ?Metres:number) is nondet.
%
%   How far (m) the gripper backs off before a motion: `table` for pickup
%   and putdown (along the grasp's approach axis; the geometry's
%   APPROACH_SWEEP, the sweep its grasps are checked for), `mate` for the
%   insertion (against the mate's insertion direction). The task planner
%   posts them in its kinematic constraints.
%
%   ```
%   ?- approach_distance(table, D).
%   D = 0.1.
%   ```
approach_distance(Motion, Metres) :-
    cell_db(approach_distances, Rows),
    member([Motion, Metres], Rows).

%!  forget_cell_database is det.
%
%   Forget the rows of the cell database asked so far, so that the next
%   question asks the bridge again (the Python side calls this when the
%   user's data folders, and so the cell file in force, change).
%
%   ```
%   ?- forget_cell_database, cell_part(peg, M).
%   M = peg.
%   ```
forget_cell_database :-
    retractall(cell_db_memo(_, _)).

%  cell_db(+Key, -Rows): rows of the cell database (iras/data/cell.json, the one
%  source of areas, instances and approach distances that Python reads too),
%  asked once per process through the bridge.
cell_db(Key, Rows) :-
    (   cell_db_memo(Key, Rows0)
    ->  true
    ;   iras_call(cell_database, [Key], Rows0),
        assertz(cell_db_memo(Key, Rows0))
    ),
    Rows = Rows0.

%!  initial_fact(?Fact) is nondet.
%
%   Fact is known to hold before the robot does anything: the effects of
%   the planner's start step. No fact about a part is ever initial.
%
%   ```
%   ?- initial_fact(gripper(G)).
%   G = open.
%   ```
initial_fact(gripper(open)).
initial_fact(mounted(parallel_jaw)).
initial_fact(available(F, yes)) :- cell_fixture(F, _).
initial_fact(slot_free(A, S)) :- area_slot(A, S).
initial_fact(in_rack(T, Rack, Slot)) :- rack_slot(Rack, Slot, T).

%!  cell_signature(-Signature:list) is det.
%
%   Signature is the sorted list of everything this module knows, the part
%   of the plan cache key that changes when the cell changes.
%
%   ```
%   ?- cell_signature(S), length(S, N).
%   N = 26.
%   ```
cell_signature(Signature) :-
    findall(tool(T, K), cell_tool(T, K), Ts),
    findall(fixture(F, K), cell_fixture(F, K), Fs),
    findall(area(A, P, C), cell_area(A, P, C), As),
    findall(rack(R, S, T), rack_slot(R, S, T), Rs),
    findall(part(I, M), cell_part(I, M), Ps),
    findall(approach(K, D), approach_distance(K, D), Ds),
    findall(F, initial_fact(F), Is),
    maplist(sort, [Ts, Fs, As, Rs, Ps, Ds, Is], Sorted),
    append(Sorted, Signature).
