:- module(rule_safety,
          [ check_rule_file/3,          % +File, +Module, -Problems
            iras_module/1               % ?Module
          ]).

/** <module> What a user's rule file may contain, checked before any of it runs

A rule file adds actions (rule/3 clauses) and facts of the cell database. It is
read here term by term, without running anything, and refused (with file and
line) when it

  - has a directive other than a declaration (`dynamic`, `discontiguous`,
    `multifile`): no `:- initialization(...)`, `:- shell(...)`, `:- op(...)`,
    `:- use_module(...)` and no `?- Goal`;
  - defines `term_expansion/2,4` or `goal_expansion/2,4` (they would run at
    load), or a clause of a module other than the one it is loaded into and
    iras's database modules (iras_module/1);
  - calls, in a clause body, anything but its own predicates, iras's
    predicates (the modules of iras_module/1, trusted as they are) and
    built-ins that SWI-Prolog's library(sandbox) accepts as safe (no files, no
    operating system, no halt, no foreign calls, no janus); a goal that is a
    variable (call(G) with G unknown) cannot be checked and is refused too.

Loops are not decidable here: loading and planning run under a time limit
(bridge:load_rule_file/3, the planner's callers).
*/

:- use_module(library(error), [must_be/2]).
:- use_module(library(lists), [member/2, append/3]).
:- use_module(library(sandbox), [safe_goal/1]).

%!  iras_module(?Module:atom) is nondet.
%
%   The modules of iras a rule file may call and add facts to.
%
%   ```
%   ?- iras_module(cell).
%   true.
%   ```
iras_module(actions).
iras_module(cell).
iras_module(goals).
iras_module(geometry).
iras_module(kinematics).
iras_module(planner).

%!  check_rule_file(+File:atom, +Module:atom, -Problems:list) is det.
%
%   Read File as a rule file for Module without running any of it and unify
%   Problems with `[error, File, Line, Message]` lists, one per term that
%   breaks the rules of this module's header (empty: the file may be loaded).
%   A syntax error ends the reading (it is one problem).
%
%   ```
%   ?- check_rule_file('examples/rules/tool_rack.pl', actions, P).
%   P = [].
%   ```
check_rule_file(File, Module, Problems) :-
    must_be(atom, File),
    must_be(atom, Module),
    setup_call_cleanup(open(File, read, S),
                       read_terms(S, File, Module, Terms, ReadProblems),
                       close(S)),
    findall(Name/Arity,
            ( member(t(T, _), Terms), clause_head(T, Module, M, H),
              M == Module, functor(H, Name, Arity) ),
            Own0),
    sort(Own0, Own),
    findall(P, ( member(t(T, L), Terms), term_problem(T, L, File, Module, Own, P) ), TermProblems),
    append(ReadProblems, TermProblems, Problems).

read_terms(S, File, Module, Terms, Problems) :-
    catch(read_term(S, T, [term_position(Pos), module(Module)]), E, true),
    (   nonvar(E)
    ->  Terms = [],
        line_of_error(E, Line),
        message_text(E, Msg),
        Problems = [[error, File, Line, Msg]]
    ;   T == end_of_file
    ->  Terms = [], Problems = []
    ;   stream_position_data(line_count, Pos, Line),
        Terms = [t(T, Line)|Rest],
        read_terms(S, File, Module, Rest, Problems)
    ).

line_of_error(E, Line) :-
    (   sub_term(stream(_, Line0, _, _), E), integer(Line0)
    ->  Line = Line0
    ;   sub_term(file(_, Line0, _, _), E), integer(Line0)
    ->  Line = Line0
    ;   Line = 0
    ).

message_text(E, Msg) :-
    (   catch(( '$messages':translate_message(E, Lines, []),
                with_output_to(string(Msg0),
                               print_message_lines(current_output, '', Lines)),
                split_string(Msg0, "", "\n ", [Msg])
              ), _, fail)
    ->  true
    ;   format(string(Msg), "~q", [E])
    ).

%   A clause's head and its module (Module unless qualified).
clause_head((:- _), _, _, _) :- !, fail.
clause_head((?- _), _, _, _) :- !, fail.
clause_head((H --> _), Module, M, H1) :- !,
    strip(H, Module, M, H0),
    (   H0 = (H2, _) -> true ; H2 = H0 ),
    functor(H2, N, A0), A is A0 + 2, functor(H1, N, A).
clause_head((H :- _), Module, M, H1) :- !, strip(H, Module, M, H1).
clause_head(H, Module, M, H1) :- strip(H, Module, M, H1).

strip(M0:G0, _, M, G) :- atom(M0), !, strip(G0, M0, M, G).
strip(G, M, M, G).

term_problem(T, Line, File, Module, Own, [error, File, Line, Msg]) :-
    term_problem_text(T, Module, Own, Msg).

term_problem_text((:- D), _, _, Msg) :- !,
    \+ declaration(D),
    format(string(Msg),
           "the directive :- ~q is not allowed in a rule file: only dynamic, discontiguous \c
            and multifile declarations are (nothing of the file was run)", [D]).
term_problem_text((?- D), _, _, Msg) :- !,
    format(string(Msg),
           "the query ?- ~q is not allowed in a rule file (nothing of the file was run)", [D]).
term_problem_text(T, Module, Own, Msg) :-
    clause_head(T, Module, M, H),
    (   var(H)
    ->  Msg = "a clause whose head is a variable"
    ;   functor(H, N, A),
        expansion_hook(N, A)
    ->  format(string(Msg),
               "the rule file defines ~w/~w, which would run while files load: not allowed",
               [N, A])
    ;   M \== Module, \+ iras_module(M)
    ->  functor(H, N, A),
        format(string(Msg),
               "the clause of ~w:~w/~w adds to module ~w: a rule file may add clauses to \c
                ~w and to iras's modules only", [M, N, A, M, Module])
    ;   body_of(T, Module, BM, B),
        body_problem(B, BM, Module, Own, Msg)
    ).

declaration(V) :- var(V), !, fail.
declaration((A, B)) :- !, declaration(A), declaration(B).
declaration(dynamic(_)).
declaration(discontiguous(_)).
declaration(multifile(_)).

expansion_hook(term_expansion, 2).
expansion_hook(term_expansion, 4).
expansion_hook(goal_expansion, 2).
expansion_hook(goal_expansion, 4).

body_of((H :- B), Module, M, B) :- !, strip(H, Module, M, _).
body_of((H --> B), Module, M, G) :- !,
    strip(H, Module, M, _),
    catch(dcg_translate_rule((H --> B), (_ :- G)), _, G = true).
body_of(_, _, _, true).

%!  body_problem(+Body, +M, +Module, +Own, -Msg) is semidet.
%
%   Msg describes the first goal of Body (a body of module M) a rule file may
%   not call; fails when every goal is allowed.
body_problem(G, _, _, _, Msg) :-
    var(G), !,
    Msg = "a goal that is a variable (call(G) with G unknown) cannot be checked: not allowed".
body_problem(M0:G, _, Module, Own, Msg) :- atom(M0), !,
    body_problem_q(G, M0, Module, Own, Msg).
body_problem(G, M, Module, Own, Msg) :-
    control(G, Subs), !,
    member(S, Subs),
    body_problem(S, M, Module, Own, Msg), !.
body_problem(G, M, Module, Own, Msg) :-
    callable(G), !,
    functor(G, N, A),
    (   M == Module, memberchk(N/A, Own)
    ->  fail                                  % its own predicates: their bodies are checked
    ;   trusted(M, G)
    ->  fail
    ;   meta_args(M, G, Plain, Goals)
    ->  (   unsafe(M, Plain, N, A, Msg)
        ->  true
        ;   member(S, Goals), body_problem(S, M, Module, Own, Msg)
        ->  true
        )
    ;   unsafe(M, G, N, A, Msg)
    ).
body_problem(G, _, _, _, Msg) :-
    format(string(Msg), "~q is not a goal", [G]).

body_problem_q(G, M, Module, Own, Msg) :-
    (   var(G)
    ->  body_problem(G, M, Module, Own, Msg)
    ;   iras_module(M), callable(G), functor(G, N, A), current_predicate(M:N/A)
    ->  fail
    ;   M == Module
    ->  body_problem(G, M, Module, Own, Msg)
    ;   callable(G)
    ->  functor(G, N, A),
        format(string(Msg),
               "calls ~w:~w/~w: a rule file may call its own predicates, iras's (~w) and \c
                safe built-ins only", [M, N, A, "actions, cell, goals, geometry, kinematics, planner"])
    ;   format(string(Msg), "~q is not a goal", [M:G])
    ).

control((A, B), [A, B]).
control((A ; B), [A, B]).
control((A -> B), [A, B]).
control((A *-> B), [A, B]).
control(\+ A, [A]).
control(call(A), [A]) :- nonvar(A).
control(once(A), [A]).
control(ignore(A), [A]).
control(forall(A, B), [A, B]).
control(findall(_, A, _), [A]).
control(findall(_, A, _, _), [A]).
control(aggregate_all(_, A, _), [A]).
control(aggregate_all(_, _, A, _), [A]).
control(bagof(_, A, _), [B]) :- strip_carets(A, B).
control(setof(_, A, _), [B]) :- strip_carets(A, B).
control(_ ^ A, [A]).

strip_carets(V, V) :- var(V), !.
strip_carets(_ ^ A, B) :- !, strip_carets(A, B).
strip_carets(A, A).

%   Predicates of iras's modules, visible in M (imported from one or defined
%   in one): trusted as they are.
trusted(M, G) :-
    (   predicate_property(M:G, imported_from(IM))
    ->  iras_module(IM)
    ;   iras_module(M),
        predicate_property(M:G, defined),
        \+ predicate_property(M:G, built_in),
        \+ predicate_property(M:G, foreign)
    ).

%   A meta-predicate's goal arguments (closures completed with fresh
%   arguments) and the goal with them replaced by `true`.
meta_args(M, G, Plain, Goals) :-
    predicate_property(M:G, meta_predicate(Spec)),
    G =.. [N|Args],
    Spec =.. [_|Specs],
    meta_split(Args, Specs, PlainArgs, Goals),
    Goals \== [],
    Plain =.. [N|PlainArgs].

meta_split([], [], [], []).
meta_split([A|As], [S|Ss], [P|Ps], Gs) :-
    (   integer(S)
    ->  neutral_closure(S, P),
        (   var(A) -> G = A
        ;   A = _:_ -> G = A
        ;   length(Extra, S), A =.. L0, append(L0, Extra, L1), G =.. L1
        ),
        Gs = [G|Gs1]
    ;   S == ^
    ->  P = true, strip_carets(A, G), Gs = [G|Gs1]
    ;   P = A, Gs = Gs1
    ),
    meta_split(As, Ss, Ps, Gs1).

unsafe(M, G, N, A, Msg) :-
    catch(( safe_goal(M:G) -> fail ; Why = "not accepted as safe" ), E, true),
    (   nonvar(E)
    ->  reason(E, Why0), Why = Why0
    ;   true
    ),
    format(string(Msg),
           "calls ~w/~w, which a rule file may not (~w): only its own predicates, iras's and \c
            built-ins without files, the operating system, halt or foreign calls are allowed",
           [N, A, Why]).

reason(error(existence_error(procedure, PI), _), Why) :- !,
    format(string(Why), "no such predicate ~q", [PI]).
reason(error(permission_error(call, sandboxed, _), _), "unsafe: it can reach beyond the planner") :- !.
reason(error(instantiation_error, _), "its goal argument cannot be checked") :- !.
reason(E, Why) :- format(string(Why), "~q", [E]).

%   A closure of S extra arguments that library(sandbox) accepts, standing for
%   a goal argument while the meta-predicate itself is checked (the goal
%   arguments are checked on their own).
neutral_closure(0, true) :- !.
neutral_closure(1, nonvar) :- !.
neutral_closure(2, =) :- !.
neutral_closure(3, plus) :- !.
neutral_closure(4, nth0) :- !.
neutral_closure(5, sub_atom) :- !.
neutral_closure(_, unknown_closure).
