:- module(planner,
          [ plan/2,                    % +Goal, -Plan
            plan/3,                    % +Goal, -Plan, +Options
            plan_result/3,             % +Goal, -Result, +Options
            plan_node/3,               % +Goal, -Node, +Options
            node_plan/2,               % +Node, -Plan
            print_node/1,              % +Node
            label_set/2,               % +PlanVar, -Labels
            default_bound/2            % +Goal, -MaxActions
          ]).

/** <module> The nonlinear constraint-posting planner of IRAS (Sec. IV, VII)

A search in the space of partial plans after Chapman's TWEAK. The domain
(what the actions are) is in actions.pl; this module only searches. It
asks the domain three things:

  - actions:apply_rule(+Goal, -Template, -Posted): a rule that can
    satisfy Goal, giving the action's template (preconditions in SPAR form,
    uncertainty check, add and delete lists) and the geometric constraints
    it posts;
  - actions:label_constraint(+Constraint, -Var, -Labels): what a posted
    geometric constraint means for the label set of a plan variable;
  - actions:initial_state(+Goals, -Facts): what the start step asserts.

## Nodes

A node is the term

    node(GoalStack, Actions, Vars, Order, Links, Rationale, Kin, Counters)

  - GoalStack: open goals `open(GoalId, Consumer, Condition, After)`, the
    top first; After lists steps the establisher must follow (set when a
    goal is re-opened by a clobberer, the white-knight case).
  - Actions: `act(Id, Name, Preconditions, UncertaintyCheck, Add, Delete)`,
    the PlannedActions, newest first; the start step `a0` asserts the
    initial state, the finish step `finish` requires the goal.
  - Vars: `pv(Name, Var)`, the plan variables. A plan variable is a Prolog
    variable; its label set is an attribute of this module (so every
    unification checks it), its non-codesignation constraints are dif/2
    goals. Codesignation is unification. These two make the first
    constraint network.
  - Order: the transitively closed prior_to relation as a successor
    graph, `Step-Successors` sorted by step: the second network.
  - Links: the satisfied goals, `link(Establisher, Condition, Consumer,
    GoalId)`.
  - Rationale: `why(GoalId, Condition, Consumer, Establisher, How)` for
    each goal moved to the satisfied list (How is `existing`, `new` or
    `white_knight(Clobberer)`) and `declobber(Kind, Clobberer, Link)` for
    each clobbering resolved (Kind is promotion, demotion, separation).
  - Kin: the kinematic constraints posted, `kin(Action, GoalId, C)`;
    never evaluated here (Sec. VII: they are left to execution).

## Search

Depth first. A successor takes the top goal and establishes it by an
existing step that is not necessarily after the consumer (newest first,
the start step last), else by a new step from a rule. New orderings,
codesignations and labels are posted; then every threat the step created
is resolved: a step K that may fall between the establisher E and the
consumer S of a link and deletes something that may codesignate with the
link's condition is declobbered by promotion (S before K), demotion (K
before E), separation (a dif/2 on one pair of the unifier) or a white
knight (the goal goes back on the stack, to be established by a step after
K). Constraints only grow along a branch, so a resolved threat stays
resolved and only new links and new steps can create threats.

## Bound

The search is complete for plans of at most MaxActions steps (option
max_actions(N), default from default_bound/2) with at most MaxReopen
white-knight re-openings (option max_reopen(N), default MaxActions): under
these bounds the space is finite and exhausted by the depth-first search,
so an unsolvable goal ends with `no_plan(Reason)`. Option max_nodes(N)
(default 200000) caps the nodes expanded; reaching it ends with
`no_plan(node_limit(N))`, which says the bound, not the goal, stopped it.
Before searching, a relaxed reachability check (delete lists ignored)
rejects goals that no chain of rules can reach, with the rule's reason.
*/

:- use_module(library(lists),
              [member/2, append/3, reverse/2, nth1/3, subtract/3, last/2]).
:- use_module(library(apply), [maplist/2, maplist/3, foldl/4, include/3, exclude/3]).
:- use_module(library(ordsets),
              [ord_union/3, ord_memberchk/2, ord_intersection/3, ord_add_element/3,
               ord_subtract/3]).
:- use_module(library(pairs), [pairs_keys/2]).
:- use_module(library(ugraphs), [vertices_edges_to_ugraph/3]).
:- use_module(library(error), [must_be/2, domain_error/2, type_error/2]).
:- use_module(library(option), [option/2, option/3]).
:- use_module(actions, []).

:- dynamic dead_end/2.               % dead_end(Reason, Count), this run only

%!  plan(+Goal, -Plan) is semidet.
%
%   Plan is a partial-order plan for Goal (a goal term or a list of goal
%   terms) under the default bounds; see plan/3. Fails, printing the
%   reason as a warning, when there is no plan within the bounds.
%
%   ```
%   ?- goals:goal(peg_in_block_clamp, G), plan(G, P), P = plan(As, _, _, _, _).
%   As = [action(a1, assemble, ...), ...].
%   ```
plan(Goal, Plan) :-
    plan(Goal, Plan, []).

%!  plan(+Goal, -Plan, +Options) is semidet.
%
%   As plan/2 with Options max_actions(N), max_reopen(N), max_nodes(N),
%   initial(Facts) (replaces the domain's initial state). Plan is the ground
%   term
%
%       plan(Actions, PriorTo, Variables, KinematicConstraints, Stats)
%
%   with Actions a list of `action(Id, Name, Args, Pre, Add, Del, Unc,
%   Geo)`, PriorTo the transitive reduction of the prior_to order as
%   `Before-After` pairs, Variables `Name-Labels` pairs (Labels `any` for
%   an unconstrained variable), KinematicConstraints `kin(ActionId, C)` and
%   Stats a list of `Key-Value` (among them `goal` and `initial`, the
%   goal and the start step's facts with the plan's variable names).
%
%   ```
%   ?- plan([t_on(a, b)], P, [max_actions(3)]).
%   ```
plan(Goal, Plan, Options) :-
    plan_result(Goal, Result, Options),
    (   Result = plan(_, _, _, _, _)
    ->  Plan = Result
    ;   Result = no_plan(Reason),
        print_message(warning, format("no plan: ~p", [Reason])),
        fail
    ).

%!  plan_result(+Goal, -Result, +Options) is det.
%
%   Result is a ground `plan(...)` term (see plan/3) or `no_plan(Reason)`.
%
%   ```
%   ?- plan_result([fixtured(block, vise, [], _, _)], R, []).
%   R = no_plan(unachievable(fixtured(block, vise, [], _, _), no_such_fixture(vise))).
%   ```
%
%   @error type_error(list, Options) if Options is not a list.
plan_result(Goal, Result, Options) :-
    must_be(list, Options),
    goal_list(Goal, Goals),
    statistics(cputime, T0),
    (   plan_node_(Goals, Node, Options, Stats0)
    ->  statistics(cputime, T1),
        Ms is (T1 - T0) * 1000,
        node_plan(Node, plan(As, Pr, Vs, Kin, Stats1)),
        append(Stats1, [planning_cpu_ms-Ms|Stats0], Stats),
        Result = plan(As, Pr, Vs, Kin, Stats)
    ;   failure_reason(Goals, Options, Reason),
        Result = no_plan(Reason)
    ).

%!  plan_node(+Goal, -Node, +Options) is semidet.
%
%   Node is the final search node (plan variables still variables, label
%   sets as attributes) of a plan for Goal; for inspection in the console.
%
%   ```
%   ?- goals:goal(peg_in_block_clamp, G), plan_node(G, N, []), print_node(N).
%   ```
plan_node(Goal, Node, Options) :-
    must_be(list, Options),
    goal_list(Goal, Goals),
    plan_node_(Goals, Node, Options, _).

goal_list(Goal, Goals) :-
    (   var(Goal)
    ->  must_be(callable, Goal)
    ;   is_list(Goal)
    ->  Goals = Goal,
        maplist(must_be(callable), Goals)
    ;   must_be(callable, Goal),
        Goals = [Goal]
    ).

plan_node_(Goals, Node, Options, [nodes_expanded-N, max_actions-MaxA]) :-
    retractall(dead_end(_, _)),
    (   option(max_actions(MaxA), Options)
    ->  must_be(nonneg, MaxA)
    ;   default_bound(Goals, MaxA)
    ),
    option(max_reopen(MaxR), Options, MaxA),
    option(max_nodes(MaxN), Options, 200000),
    (   option(initial(Init0), Options)
    ->  must_be(list, Init0), Init = Init0
    ;   actions:initial_state(Goals, Init)
    ),
    relaxed_check(Goals, Init),
    root_node(Goals, Init, Root),
    nb_setval(planner_nodes, 0),
    catch(search(Root, bound(MaxA, MaxR, MaxN), Node),
          planner_node_limit, (record_dead_end(node_limit(MaxN)), fail)),
    nb_getval(planner_nodes, N).

%!  default_bound(+Goal, -MaxActions) is det.
%
%   MaxActions is the default step bound for Goal: four steps for every
%   part the goal names (locate, pickup, one regrasp pair) plus two for
%   every fixture or area it names, at least 4.
%
%   ```
%   ?- default_bound([holding(peg, _, _)], N).
%   N = 4.
%   ```
default_bound(Goal, Max) :-
    goal_list(Goal, Goals),
    term_atoms(Goals, Atoms),
    include(is_part_name, Atoms, Parts),
    include(is_place_name, Atoms, Places),
    length(Parts, NP),
    length(Places, NF),
    Max is max(4, 4*NP + 2*NF).

term_atoms(T, Atoms) :-
    findall(A, (sub_term(A, T), atom(A)), As0),
    sort(As0, Atoms).

is_part_name(A) :- catch(actions:known_part(A), _, fail).
is_place_name(A) :-
    (   catch(cell:cell_fixture(A, _), _, fail)
    ;   catch(cell:cell_area(A, _, _), _, fail)
    ),
    !.

% -- the root ---------------------------------------------------------------------------

root_node(Goals, Init, node(Stack, Acts, Vars, Order, [], [], [], c(0, 0, 0, []))) :-
    Acts = [act(finish, finish, [goal(g0, finish, Goals, [], [])], none, [], []),
            act(a0, start, [], none, Init, [])],
    goal_vars(Goals, Vars),
    opens_of(Goals, g0, finish, Stack, []),
    Order = [a0-[finish], finish-[]].

goal_vars(Goals, Vars) :-
    term_variables(Goals, Vs),
    foldl(goal_var, Vs, 1-[], _-Vars0),
    reverse(Vars0, Vars).

goal_var(V, I-Vs, I1-[pv(Name, V)|Vs]) :-
    format(atom(Name), "goal_var_~w", [I]),
    I1 is I + 1.

%  open_goals(+Preconditions, +Consumer, -Opens): one open goal per fluent,
%  sharing the template's variables (findall/3 would copy them).
open_goals([], _, []).
open_goals([goal(G, _, Cs, _, _)|Pre], Cons, Opens) :-
    opens_of(Cs, G, Cons, Opens, Rest),
    open_goals(Pre, Cons, Rest).

opens_of([], _, _, Rest, Rest).
opens_of([C|Cs], G, Cons, [open(G, Cons, C, [])|Os], Rest) :-
    opens_of(Cs, G, Cons, Os, Rest).

% -- search -----------------------------------------------------------------------------

search(Node, _, Node) :-
    Node = node([], _, Vars, _, _, _, _, _),
    !,
    consistent_labels(Vars).
search(Node0, Bound, Node) :-
    count_node(Bound),
    Node0 = node([Open|Stack], Acts0, Vars0, Order0, Links0, Why0, Kin0, C0),
    Open = open(GId, Cons, Cond, After),
    establish(Open, node(Stack, Acts0, Vars0, Order0, Links0, Why0, Kin0, C0), Bound,
              Est, How, New, Node1),
    Link = link(Est, Cond, Cons, GId),
    findall(K-Est, member(K, After), AfterPairs),
    add_orders([Est-Cons|AfterPairs], Node1, Node2),
    Node2 = node(S2, A2, V2, O2, L2, W2, K2, C2),
    Node3 = node(S2, A2, V2, O2, [Link|L2], [why(GId, Cond, Cons, Est, How)|W2], K2, C2),
    new_threats(New, Link, Node3, Threats),
    resolve_threats(Threats, Bound, Node3, Node4),
    search(Node4, Bound, Node).

count_node(bound(_, _, MaxN)) :-
    nb_getval(planner_nodes, N0),
    N is N0 + 1,
    nb_setval(planner_nodes, N),
    (   N > MaxN
    ->  throw(planner_node_limit)
    ;   true
    ).

%  establish(+Open, +Node0, +Bound, -Establisher, -How, -NewStep, -Node)
%  NewStep is `none` or the id of the step just added.
establish(open(_, Cons, Cond, After), Node0, _, Est, How, none, Node0) :-
    Node0 = node(_, Acts, _, Order, _, _, _, _),
    member(act(Est, _, _, _, Add, _), Acts),
    Est \== Cons,
    Est \== finish,
    \+ before(Cons, Est, Order),
    \+ (member(K, After), (K == Est ; before(Est, K, Order))),
    member(Q, Add),
    Q = Cond,
    how(After, existing, How).
establish(open(GId, _Cons, Cond, After), Node0, bound(MaxA, _, _), Id, How, Id, Node) :-
    Node0 = node(Stack0, Acts0, Vars0, Order0, Links, Why, Kin0, c(NA0, NG0, NR, VC0)),
    NA0 < MaxA,
    (   actions:apply_rule(Cond, Template, Posted)
    *-> true
    ;   record_dead_end(no_rule(Cond, GId)),
        fail
    ),
    Template = template(Id, Name, Pre, Unc, Add, Del),
    NA is NA0 + 1,
    format(atom(Id), "a~w", [NA]),
    number_goals(Pre, Id, NG0, NG),
    post_all(Posted, Vars0, VC0, Vars1, VC1),
    name_template_vars(Template, Vars1, VC1, Vars2, VC2),
    post_preconditions(Pre, Vars2, VC2, Vars, VC, KinNew),
    append(KinNew, Kin0, Kin),
    open_goals(Pre, Id, Opens),
    append(Opens, Stack0, Stack),
    Acts = [act(Id, Name, Pre, Unc, Add, Del)|Acts0],
    add_orders([a0-Id, Id-finish], node(Stack, Acts, Vars, Order0, Links, Why, Kin,
                                         c(NA, NG, NR, VC)), Node),
    how(After, new, How).

how([], How, How) :- !.
how(After, _, white_knight(After)).

number_goals(Pre, Id, N0, N) :-
    foldl(number_goal(Id), Pre, N0, N).

number_goal(Id, goal(G, A, Cs, _, _), N0, N) :-
    must_be(list, Cs),
    N is N0 + 1,
    (   var(G) -> format(atom(G), "g~w", [N]) ; true ),
    (   var(A) -> A = Id ; true ).

post_preconditions(Pre, Vars0, VC0, Vars, VC, Kin) :-
    foldl(post_pre, Pre, s(Vars0, VC0, []), s(Vars, VC, Kin0)),
    reverse(Kin0, Kin).

post_pre(goal(G, A, _, Geo, KinCs), s(V0, C0, K0), s(V, C, K)) :-
    post_all(Geo, V0, C0, V, C),
    foldl(add_kin(A, G), KinCs, K0, K).

add_kin(A, G, C, K0, [kin(A, G, C)|K0]).

post_all(Cs, V0, C0, V, C) :-
    must_be(list, Cs),
    foldl(post, Cs, V0-C0, V-C).

post(plan_var(Var, Kind), V0-C0, V-C) :-
    !,
    name_var(Var, Kind, V0, C0, V, C).
post(delayed(Cond, Compute, Constraint), V0-C0, V0-C0) :-
    !,
    when(Cond, (actions:Compute, post(Constraint, V0-C0, _))).
post(Constraint, V0-C0, V0-C0) :-
    (   actions:label_constraint(Constraint, Var, Labels)
    ->  restrict(Var, Labels)
    ;   domain_error(geometric_constraint, Constraint)
    ).

%  name_var(?Var, +Kind, ...): a fresh variable gets the name Kind_N.
name_var(Var, Kind, V0, C0, V, C) :-
    (   var(Var), \+ (member(pv(_, X), V0), X == Var)
    ->  (   member(Kind-N0, C0) -> true ; actions:first_index(Kind, N0) -> true ; N0 = 1 ),
        N1 is N0 + 1,
        (   select_kind(Kind, C0, C1) -> true ; C1 = C0 ),
        C = [Kind-N1|C1],
        format(atom(Name), "~w_~w", [Kind, N0]),
        V = [pv(Name, Var)|V0]
    ;   V = V0, C = C0
    ).

select_kind(Kind, [Kind-_|T], T) :- !.
select_kind(Kind, [H|T], [H|R]) :- select_kind(Kind, T, R).

%  Variables of a template that no plan_var/2 named get the name var_N.
name_template_vars(Template, V0, C0, V, C) :-
    term_variables(Template, Vs),
    foldl(name_anon, Vs, V0-C0, V-C).

name_anon(X, V0-C0, V-C) :-
    name_var(X, var, V0, C0, V, C).

% -- label sets (attribute of this module) ----------------------------------------------

%!  label_set(+PlanVar, -Labels) is det.
%
%   Labels is the label set of PlanVar (a sorted list), `any` when it has
%   none, or `[PlanVar]` when it is bound to a constant.
%
%   ```
%   ?- actions:label_constraint(member(G, [g2, g1]), G, L), planner:restrict(G, L), label_set(G, S).
%   S = [g1, g2].
%   ```
label_set(V, Labels) :-
    (   var(V)
    ->  (   get_attr(V, planner, Labels) -> true ; Labels = any )
    ;   Labels = [V]
    ).

restrict(V, Labels0) :-
    must_be(list, Labels0),
    sort(Labels0, Labels),
    (   var(V)
    ->  (   get_attr(V, planner, Old)
        ->  ord_intersection(Old, Labels, New),
            New \== [],
            put_attr(V, planner, New)
        ;   Labels \== [],
            put_attr(V, planner, Labels)
        )
    ;   ord_memberchk(V, Labels)
    ).

%  After separating X from the constant Y, Y leaves X's label set.
exclude_label(X, Y) :-
    (   var(X), atomic(Y), get_attr(X, planner, L0)
    ->  ord_subtract(L0, [Y], L),
        L \== [],
        put_attr(X, planner, L)
    ;   true
    ).

attr_unify_hook(Labels, Other) :-
    (   var(Other)
    ->  (   get_attr(Other, planner, L2)
        ->  ord_intersection(Labels, L2, New),
            New \== [],
            put_attr(Other, planner, New)
        ;   put_attr(Other, planner, Labels)
        )
    ;   ord_memberchk(Other, Labels)
    ).

attribute_goals(V) -->
    { get_attr(V, planner, Labels) },
    [ planner:label(V, Labels) ].

%  The label sets and the dif/2 constraints admit one instantiation of all
%  plan variables at once (TWEAK's mutually consistent instantiation).
consistent_labels(Vars) :-
    \+ \+ maplist(label_var, Vars).

label_var(pv(_, V)) :-
    (   var(V), get_attr(V, planner, Labels)
    ->  member(V, Labels)
    ;   true
    ).

% -- the prior_to network ---------------------------------------------------------------

%  The prior_to network is a closed successor graph: a list Step-Successors
%  sorted by step, Successors the ordered set of every step necessarily after
%  it (the transitive closure, kept closed by add_order/3).
before(A, B, Order) :-
    memberchk(A-Succ, Order),
    ord_memberchk(B, Succ).

add_orders(Pairs, node(S, A, V, O0, L, W, K, C), node(S, A, V, O, L, W, K, C)) :-
    foldl(add_order, Pairs, O0, O).

%  add_order(+A-B, +Order0, -Order): Order0 closed; fails on a cycle. Every
%  step that is A or before A gets B and B's successors.
add_order(A-B, O0, O) :-
    (   before(A, B, O0)
    ->  O = O0
    ;   A \== B,
        \+ before(B, A, O0),
        ensure_step(A, O0, O1),
        ensure_step(B, O1, O2),
        memberchk(B-SuccB, O2),
        ord_add_element(SuccB, B, New),
        maplist(extend_succ(A, New), O2, O)
    ).

ensure_step(X, O0, O) :-
    (   memberchk(X-_, O0) -> O = O0 ; ord_union(O0, [X-[]], O) ).

extend_succ(A, New, X-S0, X-S) :-
    (   ( X == A ; ord_memberchk(A, S0) )
    ->  ord_union(S0, New, S)
    ;   S = S0
    ).

%  order_pairs(+Order, -Pairs): the closed relation as Before-After pairs.
order_pairs(Order, Pairs) :-
    findall(A-B, ( member(A-S, Order), member(B, S) ), Pairs).

% -- clobbering -------------------------------------------------------------------------

%  Threats created by a new step (against every link) and a new link
%  (against every step), as threat(Clobberer, Delete, Link) candidates.
new_threats(New, Link, node(_, Acts, _, _, Links, _, _, _), Threats) :-
    foldl(act_threats(Link), Acts, [], T1),
    (   New == none
    ->  Threats = T1
    ;   memberchk(act(New, _, _, _, _, NewDel), Acts),
        foldl(link_threats(New, NewDel, Link), Links, T1, Threats)
    ).

%  Built with foldl, not findall: a threat must share the variables of the
%  node (a copy would lose codesignations and separations).
act_threats(Link, act(K, _, _, _, _, Del), T0, T) :-
    foldl(del_threat(K, Link), Del, T0, T).

link_threats(New, Del, NewLink, L, T0, T) :-
    (   L == NewLink
    ->  T = T0
    ;   foldl(del_threat(New, L), Del, T0, T)
    ).

%  Only a delete that may codesignate with the link's condition is a candidate.
del_threat(K, Link, D, T0, T) :-
    Link = link(_, C, _, _),
    (   \+ D \= C
    ->  T = [threat(K, D, Link)|T0]
    ;   T = T0
    ).

threatens(threat(K, D, link(E, C, S, _)), Order) :-
    K \== E,
    K \== S,
    \+ before(K, E, Order),
    \+ before(S, K, Order),
    \+ D \= C.

resolve_threats([], _, Node, Node).
resolve_threats([T|Ts], Bound, Node0, Node) :-
    Node0 = node(_, _, _, Order, Links, _, _, _),
    T = threat(_, _, Link),
    (   memberchk_eq(Link, Links),
        threatens(T, Order)
    ->  declobber(T, Bound, Node0, Node1),
        resolve_threats(Ts, Bound, Node1, Node)
    ;   resolve_threats(Ts, Bound, Node0, Node)
    ).

memberchk_eq(X, [Y|Ys]) :- ( X == Y -> true ; memberchk_eq(X, Ys) ).

declobber(threat(K, _, Link), _, Node0, Node) :-          % promotion
    Link = link(_, _, S, _),
    S \== finish,
    add_orders([S-K], Node0, Node1),
    note(declobber(promotion, K, Link), Node1, Node).
declobber(threat(K, _, Link), _, Node0, Node) :-          % demotion
    Link = link(E, _, _, _),
    E \== a0,
    add_orders([K-E], Node0, Node1),
    note(declobber(demotion, K, Link), Node1, Node).
declobber(threat(K, D, Link), _, Node0, Node) :-          % separation
    Link = link(_, C, _, _),
    unifiable(D, C, Unifier),
    member(X = Y, Unifier),
    dif(X, Y),
    exclude_label(X, Y),
    note(declobber(separation(X, Y), K, Link), Node0, Node).

declobber(threat(K, _, Link), bound(_, MaxR, _), Node0, Node) :-  % white knight
    Node0 = node(S0, A, V, O, L0, W0, Kin, c(NA, NG, NR0, VC)),
    NR0 < MaxR,
    NR is NR0 + 1,
    Link = link(_, C, Cons, GId),
    exclude(==(Link), L0, L),
    exclude(is_why_for(GId, C, Cons), W0, W1),
    Node = node([open(GId, Cons, C, [K])|S0], A, V, O, L,
                [declobber(white_knight, K, Link)|W1], Kin, c(NA, NG, NR, VC)).

is_why_for(GId, C, Cons, why(G, C1, Cons1, _, _)) :-
    G == GId, C1 == C, Cons1 == Cons.

note(Entry, node(S, A, V, O, L, W, K, C), node(S, A, V, O, L, [Entry|W], K, C)).

% -- relaxed reachability (a quick "no plan" for hopeless goals) ------------------------

relaxed_check(Goals, Init) :-
    forall(member(G, Goals),
           (   relaxed(G, Init, 6)
           ->  true
           ;   record_dead_end(unachievable_goal(G)),
               fail
           )).

relaxed(G, Init, _) :-
    \+ \+ member(G, Init),
    !.
relaxed(_, _, 0) :- !, fail.
relaxed(G, Init, D) :-
    D1 is D - 1,
    copy_term(G, G1),
    catch(actions:apply_rule(G1, template(_, _, Pre, _, _, _), _), E,
          (   E == time_limit_exceeded
          ->  throw(E)                   % the caller's limit (bridge:within_seconds/2)
          ;   record_dead_end(rule_error(G, E)), fail
          )),
    forall(( member(goal(_, _, Cs, _, _), Pre), member(C, Cs) ),
           relaxed(C, Init, D1)),
    !.
%  A condition left partly open (a user's action asking for fixtured(Part, _, _, _, FPos))
%  may be established by codesignation with a step another goal brings in, which no rule
%  applied to the open condition alone can show: the relaxed check cannot refute it unless
%  the cell says why it is impossible (actions:why_not/2).
relaxed(G, _, _) :-
    \+ ground(G),
    \+ actions:why_not(G, _),
    !.

% -- failure reasons --------------------------------------------------------------------

record_dead_end(Reason0) :-
    copy_term(Reason0, Reason, _),
    numbervars(Reason, 0, _, [singletons(true)]),
    (   retract(dead_end(Reason, N0))
    ->  N is N0 + 1
    ;   N = 1
    ),
    assertz(dead_end(Reason, N)).

failure_reason(Goals, Options, Reason) :-
    (   dead_end(unachievable_goal(G), _)
    ->  (   actions:why_not(G, Why)
        ->  Reason = unachievable(G, Why)
        ;   findall(W, dead_end(rule_error(_, W), _), Ws),
            Ws = [W1|_]
        ->  Reason = unachievable(G, W1)
        ;   Reason = unachievable(G, no_rule_applies)
        )
    ;   empty_label_sets(Goals, Options, Empties)
    ->  empty_label_reason(Empties, Reason)
    ;   dead_end(node_limit(N), _)
    ->  Reason = node_limit(N)
    ;   (   option(max_actions(Max), Options) -> true ; default_bound(Goals, Max) ),
        findall(C-N, dead_end(no_rule(C, _), N), Cs),
        (   Cs == []
        ->  Reason = no_plan_within(max_actions(Max))
        ;   Reason = no_plan_within(max_actions(Max), unestablished(Cs))
        )
    ).

%  Empty label sets. A rule whose geometric computation gives an empty set (no grasp of the
%  held part is free of its mate partner: geo(mate_grasps(...), [])) still applies, so the
%  relaxed check passes it; posting `member(Grasp, [])` then fails every branch and the
%  search ends at its bound. Once the search has failed, empty_label_sets/3 looks for a goal
%  that no step can establish because every rule for it posts an empty label set, or needs
%  a precondition that is so blocked (up to depth 3; relaxed as relaxed/3 is: delete lists
%  and shared variables ignored). Such a goal has no plan under any bound, and the reason
%  names each empty set:
%
%      empty_label_set('no grasp of peg3 permits the mate peg3_in_block3_hole',
%                      [empty(grasp, peg3, mate(peg3_in_block3_hole))])
%
%  `empty(Kind, Object, For)`: the plan variable's kind (plan_var/2), the object of the
%  precondition it is an argument of, and what the step is for: `mate(MateId)` (assemble),
%  `fixture(Fixture, ContactFacePairs)` (fixture) or `step(ActionName)`.
empty_label_sets(Goals, Options, Empties) :-
    catch(empty_label_sets_(Goals, Options, Empties), _, fail).

empty_label_sets_(Goals, Options, Empties) :-
    (   option(initial(Init), Options)
    ->  true
    ;   actions:initial_state(Goals, Init)
    ),
    findall(E, ( member(G, Goals), blocked(G, Init, 3, Es), member(E, Es) ), Es0),
    lists:list_to_set(Es0, Empties),
    Empties \== [].

%  blocked(+Cond, +Init, +Depth, -Empties): no step can establish Cond: it is not initial,
%  only rules for it add it (no other rule has it as a side effect), some rule applies, and
%  each rule that applies is dead (dead_rule/4).
blocked(C, Init, D, Empties) :-
    D > 0,
    \+ memberchk_unifiable(C, Init),
    only_heads_add(C),
    copy_term(C, C1),
    findall(T-P, actions:apply_rule(C1, T, P), TPs),
    TPs \== [],
    D1 is D - 1,
    maplist(dead_rule(Init, D1), TPs, Ess),
    lists:append(Ess, Empties).

%  No rule adds a fluent that may unify with C other than as its goal (a rule whose add list
%  is not given in its head might: then C is not claimed blocked).
only_heads_add(C) :-
    \+ ( clause(actions:rule(H, template(_, _, _, _, Add, _), _), _),
         (   \+ is_list(Add)
         ;   member(A, Add), A \== H, \+ A \= C
         ) ).

%  dead_rule(+Init, +Depth, +Template-Posted, -Empties): the rule posts a label constraint
%  with an empty set (Empties describes each), or a precondition is blocked.
dead_rule(Init, D, T-P, Empties) :-
    T = template(_, Name, Pre, _, _, _),
    findall(E, ( posted_constraint(P, Pre, K),
                 empty_constraint(K, V),
                 describe_empty(V, Name, Pre, P, E) ),
            Es),
    (   Es \== []
    ->  Empties = Es
    ;   member(goal(_, _, Cs, _, _), Pre),
        member(C, Cs),
        blocked(C, Init, D, Empties)
    ->  true
    ).

posted_constraint(Posted, _, K) :-
    member(K, Posted).
posted_constraint(_, Pre, K) :-
    member(goal(_, _, _, Geo, _), Pre),
    member(K, Geo).

memberchk_unifiable(C, Init) :-
    \+ \+ member(C, Init).

empty_constraint(K, V) :-
    catch(actions:label_constraint(K, V, L), _, fail),
    L == [].

describe_empty(V, Name, Pre, Posted, empty(Kind, Object, For)) :-
    (   member(plan_var(X, K0), Posted), X == V -> Kind = K0 ; Kind = value ),
    (   member(goal(_, _, Cs, _, _), Pre), member(C, Cs), compound(C),
        C =.. [_, O|Args], atomic(O), member(A, Args), A == V
    ->  Object = O
    ;   compound(Name), arg(1, Name, O), atomic(O)
    ->  Object = O
    ;   Object = unknown
    ),
    step_purpose(Name, For0),
    copy_term(For0, For),
    numbervars(For, 0, _, [singletons(true)]).

step_purpose(assemble(_, _, Mate, _), mate(Mate)) :- atomic(Mate), !.
step_purpose(fixture(_, F, Pairs, _, _), fixture(F, Pairs)) :- !.
step_purpose(Name, step(F)) :- functor(Name, F, _).

empty_label_reason(Empties, empty_label_set(Text, Empties)) :-
    maplist(empty_text, Empties, Texts),
    atomic_list_concat(Texts, '; ', Text).

empty_text(empty(Kind, Object, mate(M)), T) :-
    !,
    format(atom(T), "no ~w of ~w permits the mate ~w", [Kind, Object, M]).
empty_text(empty(Kind, Object, fixture(F, Pairs)), T) :-
    !,
    format(atom(T), "no ~w of ~w permits fixturing it in ~w with contact pairs ~q",
           [Kind, Object, F, Pairs]).
empty_text(empty(Kind, Object, step(F)), T) :-
    format(atom(T), "no ~w of ~w permits its ~w step", [Kind, Object, F]).

% -- from a node to a plan --------------------------------------------------------------

%!  node_plan(+Node, -Plan) is det.
%
%   Plan is the ground plan term of Node (see plan/3): plan variables
%   replaced by their names, label sets listed, prior_to reduced.
%
%   ```
%   ?- plan_node([t_on(a, b)], N, [max_actions(2)]), node_plan(N, P).
%   ```
node_plan(Node, plan(Actions, PriorTo, Variables, Kin, Stats)) :-
    Node = node(_, Acts0, Vars, Order, Links0, Why0, Kin0, _),
    canonical_vars(Vars, Canon0),
    maplist(var_labels, Canon0, Labelled0),
    copy_term(t(Acts0, Kin0, Links0, Why0, Canon0, Labelled0),
              t(Acts1, Kin1, Links, Why, Canon, Labelled), _),
    maplist(bind_name, Canon),
    term_variables(t(Acts1, Kin1, Links, Why), Free),
    bind_free(Free, 1),
    memberchk(act(finish, _, [goal(_, _, GoalConds, _, _)], _, _, _), Acts1),
    memberchk(act(a0, _, _, _, Init, _), Acts1),
    exclude(is_start_or_finish, Acts1, Acts2),
    reverse(Acts2, Acts),
    maplist(export_action, Acts, Actions),
    order_pairs(Order, AllPairs),
    findall(A-B, (member(A-B, AllPairs), A \== a0, B \== finish), Pairs),
    transitive_reduction(Pairs, PriorTo),
    findall(N-any, member(N, Free), FreeVars),
    append(Labelled, FreeVars, Variables),
    reverse(Kin1, Kin2),
    findall(kin(A, C), member(kin(A, _, C), Kin2), Kin),
    findall(neq(X, Y), member(declobber(separation(X, Y), _, _), Why), Neqs0),
    sort(Neqs0, Neqs),
    findall(link(E, C, S), member(link(E, C, S, _), Links), LinkList),
    findall(K-Kind, member(declobber(Kind, K, _), Why), Decl0),
    maplist(declobber_kind, Decl0, Decl),
    length(Actions, NActs),
    Stats = [actions-NActs, neq-Neqs, links-LinkList, declobbered-Decl,
             goal-GoalConds, initial-Init].

var_labels(Name-V, Name-Labels) :-
    label_set(V, Labels).

declobber_kind(K-separation(_, _), K-separation) :- !.
declobber_kind(KD, KD).

is_start_or_finish(act(Id, _, _, _, _, _)) :- memberchk(Id, [a0, finish]).

canonical_vars(Vars, Canon) :-
    reverse(Vars, Vars1),
    foldl(canon_var, Vars1, [], Canon0),
    reverse(Canon0, Canon).

canon_var(pv(Name, V), Acc, Acc1) :-
    (   var(V), \+ (member(_-X, Acc), X == V)
    ->  Acc1 = [Name-V|Acc]
    ;   Acc1 = Acc
    ).

bind_name(Name-V) :- ( var(V) -> V = Name ; true ).

bind_free([], _).
bind_free([V|Vs], N) :-
    format(atom(V), "var_~w", [N]),
    N1 is N + 1,
    bind_free(Vs, N1).

export_action(act(Id, Name, Pre, Unc, Add, Del),
              action(Id, F, Args, Conds, Add, Del, Unc, Geo)) :-
    Name =.. [F|Args],
    findall(C, (member(goal(_, _, Cs, _, _), Pre), member(C, Cs)), Conds),
    findall(G, (member(goal(_, _, _, Gs, _), Pre), member(G0, Gs), posted_form(G0, G)), Geo).

%  A delayed constraint is exported as the constraint it posted.
posted_form(delayed(_, _, C), C) :- !.
posted_form(C, C).

%  Pairs is transitively closed: A-B is implied when some successor C of A
%  (C \== B) has B among its successors.
transitive_reduction(Pairs, Reduced) :-
    sort(Pairs, Sorted),
    vertices_edges_to_ugraph([], Sorted, Graph),
    exclude(implied(Graph), Sorted, Reduced).

implied(Graph, A-B) :-
    memberchk(A-SuccA, Graph),
    member(C, SuccA),
    C \== B,
    memberchk(C-SuccC, Graph),
    ord_memberchk(B, SuccC),
    !.

% -- printing ---------------------------------------------------------------------------

%!  print_node(+Node) is det.
%
%   Print the five parts of Node (goal stack, planned actions, variable
%   network, prior_to network, satisfied goals with their rationale).
%
%   ```
%   ?- plan_node([t_on(a, b)], N, [max_actions(2)]), print_node(N).
%   ```
print_node(Node) :-
    Node = node(Stack, Acts, Vars, Order, Links, Why, Kin, _),
    canonical_vars(Vars, Canon0),
    findall(N-Ls, (member(N-X, Canon0), label_set(X, Ls)), Labels),
    copy_term(t(Stack, Acts, Order, Links, Why, Kin, Canon0),
              t(S, A, O, L, W, K, Canon), _),
    maplist(bind_name, Canon),
    term_variables(t(S, A, L, W, K), Free),
    bind_free(Free, 1),
    format("GoalStack:~n"), forall(member(G, S), format("  ~q~n", [G])),
    format("PlannedActions:~n"),
    forall(member(act(Id, Nm, _, _, _, _), A), format("  ~w: ~q~n", [Id, Nm])),
    format("Variables (label sets):~n"),
    forall(member(N1-L1, Labels), format("  ~w: ~q~n", [N1, L1])),
    order_pairs(O, OPairs),
    format("prior_to (closed):~n  ~q~n", [OPairs]),
    format("Satisfied goals (establisher -> consumer):~n"),
    forall(member(link(E, C, Co, _), L), format("  ~w -> ~w: ~q~n", [E, Co, C])),
    format("Rationale:~n"), forall(member(Y, W), format("  ~q~n", [Y])),
    format("Kinematic constraints (posted):~n"),
    forall(member(kin(Ac, _, KC), K), format("  ~w: ~q~n", [Ac, KC])).


