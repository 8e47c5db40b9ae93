:- module(actions,
          [ apply_rule/3,              % +Goal, -Template, -Posted
            rule/3,                    % ?Goal, ?Template, ?Posted
            label_constraint/3,        % +Constraint, -Var, -Labels
            initial_state/2,           % +Goals, -Facts
            why_not/2,                 % +Goal, -Reason
            part/1,                    % ?Part
            known_part/1,              % +Part
            geo/2,                     % +Call, -Result
            clear_geometry_memo/0,     %
            check_rule_file/2,         % +File, -Problems
            action_semantics/5,        % ?Name, -Pre, -Add, -Del, -Geo
            first_index/2              % ?Kind, ?N
          ]).

/** <module> The six IRAS actions: rule and template (Fig. 5)

What the actions of the cell are, nothing about how to search (that is
planner.pl). Each action is one clause of rule/3:

    rule(Goal, template(ActionId, Name, Preconditions, UncertaintyCheck,
                        AddList, DeleteList), Posted)

read as the paper's Fig. 5: *to satisfy the goal* Goal (the head), *generate
unique identifiers* for ActionId and the precondition goal ids (left
unbound: the planner numbers them `aN`, `gN`), *compute* what the action
needs through the geometric predicates of the Python side (geo/2, e.g.
`fixture_poses`, `fixture_grasps`, `approach_point` for fixture), and *add
to the constraint network* the geometric constraints Posted (`same_pose/2`,
`member/2`, `in_pose_class/2`, and `plan_var(Var, Kind)` which names a new
plan variable). The template has preconditions in the SPAR form

    goal(GoalId, ActionId, Goals, GeometricConstraints, KinematicConstraints)

an `uncertainty_check(Kind, Args)` term (evaluated at execution time,
Sec. VI), an add list and a delete list.

Kinematic constraints are only posted: the task planner never evaluates them
(Sec. VII). They are in the form of iras/logic/prolog/kinematics.pl, so the execution
planner can call them as they are: `reachable(Grasp, Pos, Approach)` with
Approach a distance back along the grasp's approach axis (pickup, putdown)
or the fixture's approach point `[X, Y, Z]` (fixture, unfixture), and
`mate_reachable(Grasp, FixPos, MateTm, Approach)` with Approach a distance
back against the mate's insertion direction (cell:approach_distance/2).

The fluents: `gripper(open|closed)`, `holding(Object, Grasp, Location)`,
`located(Object, Pose)` (the pose of Object is known), `fixtured(Object,
Fixture, ContactFacePairs, Pos, FPos)`, `available(Fixture, yes|no)`,
`placed(Object, Area, PoseClass, Pose)`, `slot_free(Area, Slot)`,
`loose(Object)` (lying loose on the table, neither held nor fixtured),
`assembled(...)` (the goal term of Sec. VII) and, for tools,
`mounted(Tool)` and `in_rack(Tool, Rack, Slot)`.

A pickup forgets the pose of what it picks up (`located/2` is deleted): the
part is in the hand now; putting it down makes its pose known again. Only
a loose part is picked up from the table: a fixtured one comes out of the
fixture by unfixture.

User rule files are loaded into this module and add rule/3 clauses;
check_rule_file/2 says which of them are ill-formed, with file and line.
*/

:- use_module(library(lists), [member/2, append/2, append/3]).
:- use_module(library(apply), [maplist/2, maplist/3, foldl/4, include/3]).
:- use_module(library(ordsets), [ord_union/3]).
:- use_module(library(error), [must_be/2, domain_error/2, type_error/2]).
:- use_module(bridge, [iras_call/3, python_text/2]).
:- use_module(cell, [cell_fixture/2, cell_area/3, area_slot/2, initial_fact/1,
                     cell_part/2, approach_distance/2]).

:- dynamic rule/3.
:- multifile rule/3.
:- discontiguous rule/3.
:- dynamic geo_memo/2, geo_failure/2, not_a_part/1.
:- dynamic first_index/2.
:- multifile first_index/2, why_not/2, label_constraint/3.
:- dynamic why_not/2, label_constraint/3.

% -- the six actions --------------------------------------------------------------------

%!  rule(?Goal, ?Template, ?Posted) is nondet.
%
%   The action rules (see the module header). Goal is a fluent term;
%   Template and Posted as in Fig. 5.
%
%   ```
%   ?- rule(located(peg, P), template(_, Name, Pre, _, Add, _), _).
%   Name = locate(peg, P), Pre = [], Add = [located(peg, P)].
%   ```

%  locate: the sensory request. The planner inserts one wherever a part's
%  pose is needed and not known, because initial poses are never given.
rule(located(Object, Pos),
     template(_Id, locate(Object, Pos), [], uncertainty_check(none, []),
              [located(Object, Pos)], []),
     [plan_var(Pos, pos), in_pose_class(Pos, Classes)]) :-
    atom(Object),
    part(Object),
    geo(pose_classes(Object), Classes).

%  pickup: from a stable pose on the table, with a grasp that is collision
%  free in some stable pose class of the part.
rule(holding(Object, Grasp, Pos),
     template(Id, pickup(Object, Grasp, Pos),
              [ goal(_G1, Id, [gripper(open)], [], []),
                goal(_G2, Id, [loose(Object), located(Object, Pos)],
                     [in_pose_class(Pos, Classes)],
                     [reachable(Grasp, Pos, Approach)])
              ],
              uncertainty_check(pickup, [Object, Grasp, Pos]),
              [holding(Object, Grasp, Pos), gripper(closed)],
              [gripper(open), loose(Object), located(Object, Pos)]),
     [plan_var(Grasp, grasp), plan_var(Pos, pos), member(Grasp, Grasps)]) :-
    atom(Object),
    part(Object),
    approach_distance(table, Approach),
    geo(pose_classes(Object), Classes),
    table_grasps(Object, Classes, Grasps).

%  putdown: into a free slot of an area, in a given stable pose class.
rule(placed(Object, Area, Class, Pos),
     template(Id, putdown(Object, Area, Slot, Pos),
              [ goal(_G1, Id, [slot_free(Area, Slot)], [member(Slot, Slots)], []),
                goal(_G2, Id, [holding(Object, Grasp, From)], [member(Grasp, Grasps)],
                     [reachable(Grasp, Pos, Approach)])
              ],
              uncertainty_check(none, []),
              [placed(Object, Area, Class, Pos), loose(Object), located(Object, Pos),
               gripper(open)],
              [holding(Object, Grasp, From), gripper(closed), slot_free(Area, Slot)]),
     [plan_var(Slot, slot), plan_var(Pos, pos), plan_var(Grasp, grasp),
      plan_var(From, pos), in_pose_class(Pos, [Class])]) :-
    atom(Object),
    part(Object),
    atom(Area),
    cell_area(Area, _, _),
    findall(S, area_slot(Area, S), Slots),
    Slots \== [],
    approach_distance(table, Approach),
    geo(pose_classes(Object), Classes),
    member(Class, Classes),
    geo(pickup_grasps(Object, Class), Grasps).

%  fixture: Fig. 5.
rule(fixtured(Object, Fixture, ContactFacePairs, Pos, FPos),
     template(ActionId, fixture(Object, Fixture, ContactFacePairs, Pos, FPos),
              [ goal(_G1, ActionId, [available(Fixture, yes)], [], []),
                goal(_G2, ActionId, [holding(Object, Grasp, Location)],
                     [member(Grasp, OkGrasps)],
                     [reachable(Grasp, Pos, ApproachPt)])
              ],
              uncertainty_check(fixture, [Fixture, Grasp, PTm, Wo]),
              [fixtured(Object, Fixture, ContactFacePairs, Pos, FPos),
               gripper(open), available(Fixture, no)],
              [holding(Object, Grasp, Location), gripper(closed),
               available(Fixture, yes)]),
     [plan_var(Pos, fpos), plan_var(FPos, fpos), plan_var(Grasp, grasp),
      plan_var(Location, pos), same_pose(Pos, PTm), same_pose(FPos, FTm)]) :-
    atom(Object),
    atom(Fixture),
    cell_fixture(Fixture, _),
    ground(ContactFacePairs),
    part(Object),
    geo(fixture_poses(Object, Fixture, ContactFacePairs), [PTm, FTm, Wo]),
    geo(fixture_grasps(Object, Fixture, ContactFacePairs), OkGrasps),
    geo(approach_point(Fixture), ApproachPt).

%  unfixture: grasp the fixtured part, open the clamp; the part is then held
%  at its fixtured pose and the fixture is free again. Its grasp set is
%  known once the contact face pairs are (they come with the fixture step
%  that establishes the first precondition), hence the delayed constraint.
rule(holding(Object, Grasp, FPos),
     template(Id, unfixture(Object, Fixture, Grasp, FPos),
              [ goal(_G1, Id, [fixtured(Object, Fixture, ContactFacePairs, Pos, FPos)],
                     [], []),
                goal(_G2, Id, [gripper(open)],
                     [delayed(ground(ContactFacePairs),
                              geo(fixture_grasps(Object, Fixture, ContactFacePairs), Ok),
                              member(Grasp, Ok))],
                     [reachable(Grasp, FPos, ApproachPt)])
              ],
              uncertainty_check(none, []),
              [holding(Object, Grasp, FPos), gripper(closed), available(Fixture, yes)],
              [fixtured(Object, Fixture, ContactFacePairs, Pos, FPos), gripper(open),
               available(Fixture, no)]),
     [plan_var(Grasp, grasp)]) :-
    atom(Object),
    part(Object),
    cell_fixture(Fixture, _),
    geo(approach_point(Fixture), ApproachPt).

%  assemble with the base part fixtured: the paper's goal of Sec. VII.
rule(assembled(Name, gripper_held_object(Held), fixtured_object(Base),
               mate_faces(MateFaces), mate_transform(MateTm), mate_vector(MateVector),
               fixture(Fixture), contact_face_pairs(FacePairs)),
     template(Id, assemble(Held, Base, MateTm, MateVector),
              [ goal(_G1, Id, [fixtured(Base, Fixture, FacePairs, Pos, FPos)], [], []),
                goal(_G2, Id, [holding(Held, Grasp, Location)],
                     [member(Grasp, MateGrasps)],
                     [mate_reachable(Grasp, FPos, MateTm, Approach)])
              ],
              uncertainty_check(assemble, [Held, Base, Grasp, MateTm]),
              [assembled(Name, gripper_held_object(Held), fixtured_object(Base),
                         mate_faces(MateFaces), mate_transform(MateTm),
                         mate_vector(MateVector), fixture(Fixture),
                         contact_face_pairs(FacePairs)),
               gripper(open)],
              [holding(Held, Grasp, Location), gripper(closed)]),
     [plan_var(Pos, fpos), plan_var(FPos, fpos), plan_var(Grasp, grasp),
      plan_var(Location, pos)]) :-
    atom(Held), atom(Base), atom(Fixture),
    part(Held), part(Base),
    approach_distance(mate, Approach),
    geo(mate_grasps(Held, MateTm, Fixture, FacePairs), MateGrasps).

%  assemble with the base part standing on the table in a given pose class:
%  the goal that needs no fixture.
rule(assembled(Name, gripper_held_object(Held), placed_object(Base, Area, Class),
               mate_faces(MateFaces), mate_transform(MateTm), mate_vector(MateVector)),
     template(Id, assemble(Held, Base, MateTm, MateVector),
              [ goal(_G1, Id, [placed(Base, Area, Class, Pos)], [], []),
                goal(_G2, Id, [holding(Held, Grasp, Location)],
                     [member(Grasp, MateGrasps)],
                     [mate_reachable(Grasp, Pos, MateTm, Approach)])
              ],
              uncertainty_check(assemble, [Held, Base, Grasp, MateTm]),
              [assembled(Name, gripper_held_object(Held), placed_object(Base, Area, Class),
                         mate_faces(MateFaces), mate_transform(MateTm),
                         mate_vector(MateVector)),
               gripper(open)],
              [holding(Held, Grasp, Location), gripper(closed)]),
     [plan_var(Pos, pos), plan_var(Grasp, grasp), plan_var(Location, pos)]) :-
    atom(Held), atom(Base), atom(Area), atom(Class),
    part(Held), part(Base),
    cell_area(Area, _, _),
    approach_distance(mate, Approach),
    geo(mate_grasps(Held, MateTm, none, []), MateGrasps).

%  Fig. 14 names the two poses of the fixtured part fpos_0 and fpos_1.
first_index(fpos, 0).

%  The grasps usable for a pickup from some stable pose class (remembered).
table_grasps(Object, Classes, Grasps) :-
    model_of(Object, Model),
    (   geo_memo(table_grasps(Model, Classes), G0)
    ->  true
    ;   foldl(add_class_grasps(Object), Classes, [], G0),
        assertz(geo_memo(table_grasps(Model, Classes), G0))
    ),
    Grasps = G0,
    Grasps \== [].

add_class_grasps(Object, Class, G0, G) :-
    geo(pickup_grasps(Object, Class), Gs0),
    sort(Gs0, Gs),
    ord_union(G0, Gs, G).

% -- what the planner asks --------------------------------------------------------------

%!  apply_rule(+Goal, -Template, -Posted) is nondet.
%
%   A rule/3 clause whose head matches Goal, run, with its template checked
%   for form. The planner's only way to the actions.
%
%   ```
%   ?- apply_rule(located(peg, P), T, Posted).
%   T = template(_, locate(peg, P), [], uncertainty_check(none, []), [located(peg, P)], []).
%   ```
%
%   @error domain_error(action_template, T) naming the rule's file and line
%   if a rule gives an ill-formed template.
apply_rule(Goal, Template, Posted) :-
    must_be(callable, Goal),
    clause(rule(Goal, Template, Posted), Body, Ref),
    call(Body),
    (   template_problem(Template, Posted, Problem)
    ->  clause_location(Ref, File, Line),
        throw(error(domain_error(action_template, Problem),
                    context(rule_clause(File, Line), Problem)))
    ;   true
    ).

clause_location(Ref, File, Line) :-
    (   clause_property(Ref, file(File)) -> true ; File = unknown ),
    (   clause_property(Ref, line_count(Line)) -> true ; Line = 0 ).

%  template_problem(+Template, +Posted, -Problem): the first thing wrong.
template_problem(T, _, not_a_template(T)) :-
    \+ (nonvar(T), T = template(_, _, _, _, _, _)),
    !.
template_problem(template(Id, _, _, _, _, _), _, action_id_bound(Id)) :-
    nonvar(Id),
    !.
template_problem(template(_, Name, _, _, _, _), _, name_not_callable(Name)) :-
    \+ callable(Name),
    !.
template_problem(template(_, _, Pre, _, _, _), _, preconditions_not_a_list(Pre)) :-
    \+ is_list(Pre),
    !.
template_problem(template(_, _, Pre, _, _, _), _, bad_precondition(P)) :-
    member(P, Pre),
    \+ ( nonvar(P),
         P = goal(_, _, Gs, Geo, Kin),
         is_list(Gs), Gs \== [], is_list(Geo), is_list(Kin),
         maplist(callable, Gs) ),
    !.
template_problem(template(_, _, _, U, _, _), _, bad_uncertainty_check(U)) :-
    \+ (nonvar(U), (U == none ; U = uncertainty_check(_, L), is_list(L))),
    !.
template_problem(template(_, _, _, _, Add, _), _, add_list_not_a_list(Add)) :-
    \+ (is_list(Add), maplist(callable, Add)),
    !.
template_problem(template(_, _, _, _, _, Del), _, delete_list_not_a_list(Del)) :-
    \+ (is_list(Del), maplist(callable, Del)),
    !.
template_problem(_, Posted, posted_not_a_list(Posted)) :-
    \+ is_list(Posted),
    !.

%!  label_constraint(+Constraint, -Var, -Labels) is semidet.
%
%   A geometric constraint restricts the label set of the plan variable Var
%   to Labels: `member(V, Set)`, `same_pose(V, PoseId)` (V is the pose
%   PoseId), `in_pose_class(V, Classes)` (V lies in one of the stable pose
%   classes Classes). `delayed(Cond, Compute, C)` waits until Cond holds
%   (when/2), runs Compute and then posts C.
%
%   ```
%   ?- label_constraint(same_pose(P, tm_1), V, L).
%   V = P, L = [tm_1].
%   ```
label_constraint(member(V, Set), V, Set) :- is_list(Set).
label_constraint(same_pose(V, PoseId), V, [PoseId]) :- atomic(PoseId).
label_constraint(in_pose_class(V, Classes), V, Classes) :- is_list(Classes).

%!  initial_state(+Goals:list, -Facts:list) is det.
%
%   Facts is what the start step asserts: the known state of the cell
%   (cell:initial_fact/1) and, for every part the goal names, that it lies
%   loose on the table (`loose(Part)`: it was thrown there), where is not
%   known.
%
%   ```
%   ?- initial_state([holding(peg, _, _)], F), memberchk(loose(peg), F).
%   true.
%   ```
initial_state(Goals, Facts) :-
    findall(F, initial_fact(F), Cell),
    findall(loose(P), ( sub_term(P, Goals), atom(P), known_part(P) ), Loose0),
    sort(Loose0, Loose),
    append(Cell, Loose, Facts).

%!  why_not(+Goal, -Reason) is semidet.
%
%   Reason says why no rule can satisfy Goal in this cell.
%
%   ```
%   ?- why_not(fixtured(block, vise, [], _, _), R).
%   R = no_such_fixture(vise).
%   ```
why_not(fixtured(_, F, _, _, _), no_such_fixture(F)) :-
    atom(F), \+ cell_fixture(F, _), !.
why_not(assembled(_, _, fixtured_object(_), _, _, _, fixture(F), _), no_such_fixture(F)) :-
    atom(F), \+ cell_fixture(F, _), !.
why_not(placed(_, A, _, _), no_such_area(A)) :-
    atom(A), \+ cell_area(A, _, _), !.
why_not(G, unknown_part(P)) :-
    compound(G),
    goal_part(G, P),
    atom(P), \+ part(P), !.
why_not(G, geometry(Call, Message)) :-     % a failure of a call the goal itself makes first
    compound(G),
    geo_failure(Call, Message),
    forall(( sub_term(A, Call), atom(A), A \== [] ),
           ( sub_term(B, G), atom(B), ( B == A ; model_of(B, A) ) )),
    !.
why_not(G, geometry(Call, Message)) :-
    geo_failure(Call, Message),
    \+ \+ ( sub_term(A, Call), atom(A), sub_term(B, G), B == A ),
    !.

%   goal_part(+Goal, -Part) is nondet: the parts a goal names (an
%   assembled/6,8 goal names them in its object arguments, not in its
%   first, the assembly's name).
goal_part(G, P) :-
    G =.. [assembled, _ | Args],
    !,
    member(A, Args),
    (   A = gripper_held_object(P)
    ;   A = fixtured_object(P)
    ;   A = placed_object(P, _, _)
    ).
goal_part(G, P) :-
    arg(1, G, P).

%!  part(?Part:atom) is semidet.
%
%   Part is a part the geometry knows (it has stable pose classes).
%
%   ```
%   ?- part(peg).
%   true.
%   ```
part(P) :-
    atom(P),
    geo(pose_classes(P), Cs),
    Cs \== [].

%!  known_part(+Part:atom) is semidet.
%
%   As part/1, but a name the geometry does not know is not remembered as
%   a failure (for probing the atoms of a goal).
%
%   ```
%   ?- known_part(clamp).
%   false.
%   ```
known_part(P0) :-
    atom(P0),
    model_of(P0, P),
    (   geo_memo(pose_classes(P), R)
    ->  R \== '$failed', R \== []
    ;   not_a_part(P)
    ->  fail
    ;   catch(geo_call(pose_classes, [P], R), error(_, _), fail)
    ->  assertz(geo_memo(pose_classes(P), R)),
        R \== []
    ;   assertz(not_a_part(P)),
        fail
    ).

% -- the geometric predicates (Python), computed once ---------------------------------

%!  geo(+Call, -Result) is semidet.
%
%   Result of the registered Python predicate Call (`Name(Args...)`), asked
%   once per process and remembered (geometric label sets depend only on
%   the models, which do not change while iras runs; clear_geometry_memo/0
%   forgets). A Python error fails the call and is remembered as the reason
%   (why_not/2).
%
%   ```
%   ?- geo(pose_classes(block), Cs).
%   ```
geo(Call0, Result) :-
    Call0 =.. [Name|Args0],
    maplist(model_of, Args0, Args),
    Call =.. [Name|Args],
    (   geo_memo(Call, R0)
    ->  R0 \== '$failed',
        Result = R0
    ;   catch(geo_call(Name, Args, R1), error(E, _), (note_failure(Call, E), R1 = '$failed')),
        assertz(geo_memo(Call, R1)),
        R1 \== '$failed',
        Result = R1
    ).

%  geo_call(+Name, +Args, -Result): the geometry layer's registered
%  predicate Name (iras/geometry/predicates.py, see docs/predicates.md).
geo_call(Name, Args, Result) :-
    iras_call(Name, Args, Result).

%  A part instance stands for its model in every geometric call.
model_of(A, M) :-
    (   atom(A), cell_part(A, M0) -> M = M0 ; M = A ).

note_failure(Call, E) :-
    (   E = python_error(Class, Msg0)
    ->  python_text(Msg0, Text),
        format(atom(Msg), "~w: ~w", [Class, Text])
    ;   format(atom(Msg), "~q", [E])
    ),
    (   geo_failure(Call, _) -> true ; assertz(geo_failure(Call, Msg)) ).

%!  clear_geometry_memo is det.
%
%   Forget every remembered geometric result.
%
%   ```
%   ?- clear_geometry_memo.
%   true.
%   ```
clear_geometry_memo :-
    retractall(geo_memo(_, _)),
    retractall(not_a_part(_)),
    retractall(geo_failure(_, _)).

% -- STRIPS semantics, for the validator ------------------------------------------------

%!  action_semantics(?Name, -Pre, -Add, -Del, -Geo) is nondet.
%
%   The STRIPS reading of each action template, with the template's
%   variables as they are: for every rule, Name is the action name term,
%   Pre the flat list of precondition fluents, Add and Del the lists, Geo
%   the precondition's geometric constraints. The plan validator reads
%   these facts (with the geometry left out) instead of the planner.
%
%   ```
%   ?- action_semantics(fixture(O, F, C, P, Fp), Pre, Add, Del, _).
%   Pre = [available(F, yes), holding(O, _, _)], ...
%   ```
action_semantics(Name, Pre, Add, Del, Geo) :-
    clause(rule(_, template(_, Name, PreGoals, _, Add, Del), _), _),
    maplist(goal_parts, PreGoals, Css, Gss),
    append(Css, Pre),
    append(Gss, Geo).

goal_parts(goal(_, _, Cs, Gs, _), Cs, Gs).

% -- user rule files --------------------------------------------------------------------

%!  check_rule_file(+File:atom, -Problems:list) is det.
%
%   Problems lists `problem(File, Line, Message)` for every rule/3 clause
%   loaded from File whose template is ill-formed on its face (not a
%   template/6 term, preconditions not goal/5 terms, add or delete list not
%   a list), and for a file that defines no rule at all.
%
%   ```
%   ?- check_rule_file('tests/planning/rules/tool_rack.pl', P).
%   P = [].
%   ```
check_rule_file(File0, Problems) :-
    must_be(atom, File0),
    absolute_file_name(File0, File),
    findall(Ref, ( clause(rule(_, _, _), _, Ref),
                   clause_property(Ref, file(F)), same_file(F, File) ), Refs),
    (   Refs == []
    ->  Problems = [problem(File, 0, "the file defines no action: no rule/3 clause")]
    ;   findall(problem(File, Line, Msg),
                ( member(Ref, Refs),
                  clause(rule(G, T, P), _, Ref),
                  static_problem(G, T, P, Msg),
                  clause_location(Ref, _, Line) ),
                Problems)
    ).

static_problem(G, _, _, Msg) :-
    \+ compound(G), \+ atom(G),
    term_text(G, GT),
    format(string(Msg), "the goal of a rule must be a fluent term, not ~s", [GT]).
static_problem(_, T, _, Msg) :-
    nonvar(T),
    \+ T = template(_, _, _, _, _, _),
    term_text(T, TT),
    format(string(Msg), "ill-formed action: the template must be template(Id, Name, Preconditions, UncertaintyCheck, AddList, DeleteList), not ~s", [TT]).
static_problem(_, T, _, Msg) :-
    nonvar(T),
    T = template(_, _, Pre, _, _, _),
    nonvar(Pre),
    (   \+ is_list(Pre)
    ->  term_text(Pre, PT),
        format(string(Msg), "ill-formed action: preconditions must be a list, not ~s", [PT])
    ;   member(P, Pre), nonvar(P),
        \+ P = goal(_, _, _, _, _),
        term_text(P, PT),
        format(string(Msg), "ill-formed action: precondition ~s is not goal(Id, ActionId, Goals, GeometricConstraints, KinematicConstraints)", [PT])
    ).
static_problem(_, T, _, Msg) :-
    nonvar(T),
    T = template(_, _, _, _, Add, Del),
    member(Which-L, [add-Add, delete-Del]),
    nonvar(L), \+ is_list(L),
    term_text(L, LT),
    format(string(Msg), "ill-formed action: the ~w list must be a list, not ~s", [Which, LT]).

static_problem(_, T, _, Msg) :-
    nonvar(T),
    T = template(_, _, Pre, _, _, _),
    is_list(Pre),
    member(P, Pre), nonvar(P),
    P = goal(_, _, Gs, Geo, Kin),
    (   \+ (is_list(Gs), Gs \== [])
    ->  What = "its goals must be a non-empty list of fluents"
    ;   \+ is_list(Geo)
    ->  What = "its geometric constraints must be a list"
    ;   \+ is_list(Kin)
    ->  What = "its kinematic constraints must be a list"
    ),
    term_text(P, PT),
    format(string(Msg), "ill-formed action: precondition ~s: ~s", [PT, What]).
static_problem(_, T, _, Msg) :-
    nonvar(T),
    T = template(Id, _, _, _, _, _),
    nonvar(Id),
    format(string(Msg), "ill-formed action: the action id must be left unbound (the planner numbers actions), not ~q", [Id]).
static_problem(_, _, Posted, Msg) :-
    nonvar(Posted), \+ is_list(Posted),
    term_text(Posted, PT),
    format(string(Msg), "ill-formed action: the posted constraints must be a list, not ~s", [PT]).

%  term_text(+Term, -Text): Term as source text, variables as A, B, ...
term_text(T, Text) :-
    copy_term(T, T1),
    numbervars(T1, 0, _),
    format(string(Text), "~W", [T1, [quoted(true), numbervars(true)]]).
