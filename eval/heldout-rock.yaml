# heldout-rock expanded to explicit patches (vicdata surfaces_to_yaml); the suite is vicdata/surfaces/suites/heldout-rock.yaml
name: heldout-rock-0
patches:
- length: 0.15246
  friction: 0.35
  offset: 0.01234287796215875
  tilt_deg: 9.197298925937362
- length: 0.14345
  friction: 0.35
  offset: 0.01383669614079015
  tilt_deg: -8.601306856381894
- length: 0.17044
  friction: 0.35
  offset: 0.0014209071801922911
  tilt_deg: -1.0532370108945632
- length: 0.17664
  friction: 0.35
  offset: -0.005114967914163481
  tilt_deg: -3.2202359418180864
- length: 0.19808
  friction: 0.35
  offset: -0.012543466968408464
  tilt_deg: -1.4224717572789625
- length: 0.10447
  friction: 0.7
  offset: -0.012646582764080875
  tilt_deg: 2.5827701846466993
- length: 0.18786
  friction: 0.7
  offset: -0.002407328159827733
  tilt_deg: 4.79727112444177
- length: 0.16389
  friction: 0.7
  offset: -0.002881058505611947
  tilt_deg: -5.822890981661304
- length: 0.11492
  friction: 0.7
  offset: -0.009259515961565963
  tilt_deg: 1.971857334788768
- length: 0.19311
  friction: 0.7
  offset: 0.0018188134189363603
  tilt_deg: 5.384063489894008
- length: 0.12119
  friction: 0.8
  offset: 0.01577093986109239
  tilt_deg: 4.578137151957967
- length: 0.11773
  friction: 0.8
  offset: 0.017975327333138683
  tilt_deg: -2.575381644544902
- length: 0.08114
  friction: 0.8
  offset: 0.016792333935056275
  tilt_deg: 2.067662263486916
- length: 0.08035
  friction: 0.8
  offset: 0.011362663627576822
  tilt_deg: -9.737600239880813
- length: 0.14812
  friction: 0.8
  offset: 0.012943296502577747
  tilt_deg: 6.528209207569654
- length: 0.18277
  friction: 0.8
  offset: 0.014756701624628037
  tilt_deg: -4.169260821086632
- length: 0.15253
  friction: 0.8
  offset: 0.0035623991256689674
  tilt_deg: -3.4012893007603733
- length: 0.10498
  friction: 0.2
  offset: 0.0013117707161573212
  tilt_deg: 2.4894393655639937
- length: 0.10214
  friction: 0.2
  offset: 0.0032086357867403196
  tilt_deg: -0.43215547493771544
- length: 0.15898
  friction: 0.2
  offset: 0.005466189817330807
  tilt_deg: 1.9041786959722826
- length: 0.10276
  friction: 0.2
  offset: 0.002140395819800755
  tilt_deg: -6.626060438902385
- length: 0.13441
  friction: 0.2
  offset: -0.006501594406329675
  tilt_deg: -2.278044305327249
---
name: heldout-rock-1
patches:
- length: 0.08188
  friction: 0.8
  offset: -0.004189404790217241
  tilt_deg: -5.842760017645371
- length: 0.08914
  friction: 0.8
  offset: -0.00843017433010321
  tilt_deg: -0.06603056021681455
- length: 0.09183
  friction: 0.8
  offset: -0.007560800822609556
  tilt_deg: 1.1488042372384
- length: 0.09583
  friction: 0.8
  offset: 0.005059873356323609
  tilt_deg: 13.722027991234903
- length: 0.11042
  friction: 0.8
  offset: 0.020794568702772184
  tilt_deg: 4.179758263667734
- length: 0.12326
  friction: 0.8
  offset: 0.01960786686547333
  tilt_deg: -4.842689562813497
- length: 0.10414
  friction: 0.8
  offset: 0.009208403446650672
  tilt_deg: -5.678999234493685
- length: 0.17407
  friction: 0.8
  offset: 0.008625609413480853
  tilt_deg: 3.022253104217537
- length: 0.1256
  friction: 0.5
  offset: 0.014390945933787315
  tilt_deg: 1.0674468414625684
- length: 0.12448
  friction: 0.5
  offset: 0.003000589874533251
  tilt_deg: -11.409464047660403
- length: 0.12531
  friction: 0.5
  offset: -0.009212460382516031
  tilt_deg: 0.3177130192186497
- length: 0.12298
  friction: 0.5
  offset: -0.017874465804598106
  tilt_deg: -8.335596410439226
- length: 0.11253
  friction: 0.5
  offset: -0.01653257905645099
  tilt_deg: 10.424396431942656
- length: 0.10453
  friction: 0.5
  offset: 0.0023467103627166884
  tilt_deg: 9.267157899795125
- length: 0.13226
  friction: 0.5
  offset: 0.008850460120093455
  tilt_deg: -1.7532538454025388
- length: 0.12723
  friction: 0.35
  offset: 0.005999702863386752
  tilt_deg: -0.7443970147357956
- length: 0.1549
  friction: 0.35
  offset: 0.00927064344444812
  tilt_deg: 3.0284041920106164
- length: 0.09253
  friction: 0.35
  offset: 0.013632709504078234
  tilt_deg: 0.3276610583312367
- length: 0.16115
  friction: 0.35
  offset: 0.011689795475701748
  tilt_deg: -1.569327303783754
- length: 0.16938
  friction: 0.35
  offset: 0.010405246283688285
  tilt_deg: 0.6243811230009012
- length: 0.11086
  friction: 0.5
  offset: 0.009890988697181472
  tilt_deg: -1.485247598101021
- length: 0.14652
  friction: 0.5
  offset: 0.0045706946125342995
  tilt_deg: -3.0340796384554847
- length: 0.15909
  friction: 0.5
  offset: 0.0010913164726650383
  tilt_deg: 0.2907888057832474
- length: 0.14719
  friction: 0.5
  offset: 0.0010425777699790732
  tilt_deg: -0.352241178430659
- length: 0.10285
  friction: 0.5
  offset: -0.00017237939368664888
  tilt_deg: -0.8494934438214176
---
name: heldout-rock-2
patches:
- length: 0.12286
  friction: 0.7
  offset: 0.006742297655972027
  tilt_deg: 6.263472719475482
- length: 0.12046
  friction: 0.7
  offset: 0.018120542145198974
  tilt_deg: 4.401419382684876
- length: 0.09436
  friction: 0.7
  offset: 0.022996274858486265
  tilt_deg: 0.2911954349779659
- length: 0.19146
  friction: 0.7
  offset: 0.020407254817229874
  tilt_deg: -1.6925884231369217
- length: 0.19877
  friction: 0.7
  offset: 0.00988571400571225
  tilt_deg: -4.426061791062907
- length: 0.08034
  friction: 0.7
  offset: -0.002101868823806391
  tilt_deg: -6.102698254688921
- length: 0.09853
  friction: 0.35
  offset: -0.005384310333652711
  tilt_deg: 1.1772749824201676
- length: 0.11993
  friction: 0.35
  offset: -0.004134461144554879
  tilt_deg: 0.22687229054769875
- length: 0.15133
  friction: 0.35
  offset: -0.007471053908389188
  tilt_deg: -2.704355502376279
- length: 0.09605
  friction: 0.35
  offset: 0.0013791410523731965
  tilt_deg: 14.504608202483144
- length: 0.19122
  friction: 0.35
  offset: 0.004511937048118617
  tilt_deg: -5.550606986614139
- length: 0.1162
  friction: 0.35
  offset: -0.0010490006486781334
  tilt_deg: 3.6738161022591242
- length: 0.12168
  friction: 0.35
  offset: 0.0008315586661837666
  tilt_deg: -1.7416331695221803
- length: 0.18414
  friction: 0.7
  offset: -0.000318747638209607
  tilt_deg: 0.4353767987299298
- length: 0.09752
  friction: 0.7
  offset: -0.004679221245777287
  tilt_deg: -5.924703792679091
- length: 0.08216
  friction: 0.7
  offset: -0.00656822398095031
  tilt_deg: 4.414098379913667
- length: 0.13149
  friction: 0.7
  offset: 0.0021236334511271224
  tilt_deg: 4.7999943649008205
- length: 0.10459
  friction: 0.7
  offset: 0.006675126537545888
  tilt_deg: -1.0618277302047363
- length: 0.11882
  friction: 0.7
  offset: 0.0055614180310380405
  tilt_deg: -0.13930553181621685
- length: 0.19779
  friction: 0.35
  offset: 0.007566404770443708
  tilt_deg: 1.2450988372971796
- length: 0.1946
  friction: 0.35
  offset: 0.011842482868680851
  tilt_deg: 1.252090387642121
- length: 0.14278
  friction: 0.35
  offset: 0.009039842112493781
  tilt_deg: -3.9498491593100544
- length: 0.17494
  friction: 0.35
  offset: 0.00012260818095155643
  tilt_deg: -2.6104317969371835
---
name: heldout-rock-3
patches:
- length: 0.1108
  friction: 0.35
  offset: -0.007701614446546486
  tilt_deg: -7.914437597020918
- length: 0.17025
  friction: 0.35
  offset: -0.0015680961856733757
  tilt_deg: 9.231407740924961
- length: 0.1517
  friction: 0.35
  offset: 0.013190377979495887
  tilt_deg: 0.6974417347840427
- length: 0.10604
  friction: 0.35
  offset: 0.008308248393875142
  tilt_deg: -6.248757748184244
- length: 0.18355
  friction: 0.35
  offset: -0.0016678584069164948
  tilt_deg: -2.601967123798567
- length: 0.14427
  friction: 0.35
  offset: -0.0037641745548547653
  tilt_deg: 1.6471479281823405
- length: 0.09313
  friction: 0.2
  offset: -0.009048105591900077
  tilt_deg: -8.97968819218749
- length: 0.0902
  friction: 0.2
  offset: -0.011727868304020303
  tilt_deg: 5.922444339667485
- length: 0.16597
  friction: 0.2
  offset: -0.00500869636316658
  tilt_deg: 1.408676520713134
- length: 0.18797
  friction: 0.2
  offset: 0.0007027828713308884
  tilt_deg: 2.2366784673101283
- length: 0.14226
  friction: 0.2
  offset: -0.0023529501973662157
  tilt_deg: -5.402206430376602
- length: 0.09752
  friction: 0.2
  offset: -0.014125096494734216
  tilt_deg: -5.907861859855446
- length: 0.16457
  friction: 0.5
  offset: -0.015001558076990905
  tilt_deg: 2.9005404389988887
- length: 0.11955
  friction: 0.5
  offset: -0.00534080731945351
  tilt_deg: 5.249090784494431
- length: 0.1977
  friction: 0.5
  offset: -0.005878978160697606
  tilt_deg: -3.4906682040696273
- length: 0.1705
  friction: 0.5
  offset: -0.004765834158801657
  tilt_deg: 4.789499646517097
- length: 0.11065
  friction: 0.5
  offset: 0.01216443424247311
  tilt_deg: 10.032206727935714
- length: 0.19564
  friction: 0.35
  offset: 0.0139334944226318
  tilt_deg: -4.686054749524863
- length: 0.0837
  friction: 0.35
  offset: 0.012112136196769792
  tilt_deg: 8.422870671326598
- length: 0.12851
  friction: 0.35
  offset: 0.012818556077794528
  tilt_deg: -4.883999179538328
- length: 0.14535
  friction: 0.35
  offset: 0.0009012916068642778
  tilt_deg: -5.05359350014823
- length: 0.1501
  friction: 0.35
  offset: 0.0014194372127589866
  tilt_deg: 5.286913427176342
---
name: heldout-rock-4
patches:
- length: 0.09562
  friction: 0.7
  offset: 0.0013080087358508902
  tilt_deg: 1.5671342918711844
- length: 0.15448
  friction: 0.7
  offset: 0.009127869082869838
  tilt_deg: 4.819023944005587
- length: 0.14726
  friction: 0.7
  offset: 0.01271555498376959
  tilt_deg: -2.274268001072632
- length: 0.15701
  friction: 0.7
  offset: 0.0038682399322767574
  tilt_deg: -4.314752952577847
- length: 0.13899
  friction: 0.7
  offset: -0.00480380047035248
  tilt_deg: -2.2651671471149606
- length: 0.17355
  friction: 0.7
  offset: -0.0034338537418479543
  tilt_deg: 2.7175457387269146
- length: 0.17246
  friction: 0.2
  offset: 4.921395065835856e-05
  tilt_deg: -0.4224316743718243
- length: 0.12677
  friction: 0.2
  offset: -0.009925863916132977
  tilt_deg: -8.381797891194044
- length: 0.17446
  friction: 0.2
  offset: -0.008084204527590608
  tilt_deg: 7.3042304719792766
- length: 0.10561
  friction: 0.2
  offset: 0.007378798349235494
  tilt_deg: 4.6360554758429044
- length: 0.19231
  friction: 0.2
  offset: 0.015355502842678946
  tilt_deg: 2.200455927575702
- length: 0.12037
  friction: 0.5
  offset: 0.018658522160350348
  tilt_deg: -0.3728428044377247
- length: 0.16917
  friction: 0.5
  offset: 0.01764689851567793
  tilt_deg: -0.41994760623579264
- length: 0.11972
  friction: 0.5
  offset: 0.010464240540864488
  tilt_deg: -6.256571068516969
- length: 0.13714
  friction: 0.5
  offset: 0.00016720637882451954
  tilt_deg: -3.117272251486288
- length: 0.14884
  friction: 0.5
  offset: -0.0060130002305923205
  tilt_deg: -1.8823812949254515
- length: 0.12772
  friction: 0.5
  offset: -0.007720004616048444
  tilt_deg: 0.6628750994719029
- length: 0.18049
  friction: 0.8
  offset: 0.00467117078945389
  tilt_deg: 7.357254998408726
- length: 0.12368
  friction: 0.8
  offset: 0.0024470653351405525
  tilt_deg: -12.647246390799138
- length: 0.08079
  friction: 0.8
  offset: -0.007007598767880728
  tilt_deg: 6.246906567604137
- length: 0.14761
  friction: 0.8
  offset: -0.0018051896357120516
  tilt_deg: 0.6060016461269607
- length: 0.15927
  friction: 0.8
  offset: 0.008495098272635126
  tilt_deg: 6.816843838454507
---
name: heldout-rock-5
patches:
- length: 0.19167
  friction: 0.5
  offset: -0.003283088373692377
  tilt_deg: -1.9620553284734468
- length: 0.18018
  friction: 0.5
  offset: -0.009628120426924212
  tilt_deg: -1.9465972303148358
- length: 0.13962
  friction: 0.5
  offset: -0.02135387455498216
  tilt_deg: -7.074552649450584
- length: 0.19335
  friction: 0.5
  offset: -0.02783939882995478
  tilt_deg: 1.2907731014714798
- length: 0.13954
  friction: 0.5
  offset: -0.028003972824476992
  tilt_deg: -1.9232561109947026
- length: 0.1693
  friction: 0.2
  offset: -0.02442153920147906
  tilt_deg: 4.004034047704252
- length: 0.17983
  friction: 0.2
  offset: -0.015133209186440563
  tilt_deg: 2.1420008286297665
- length: 0.18281
  friction: 0.2
  offset: -0.008233569649937255
  tilt_deg: 2.215758636826602
- length: 0.18391
  friction: 0.2
  offset: 0.0005941689395478015
  tilt_deg: 3.293195643187105
- length: 0.1879
  friction: 0.2
  offset: -0.0003062433479334957
  tilt_deg: -3.7704875084776246
- length: 0.13743
  friction: 0.5
  offset: -0.0022329997784600398
  tilt_deg: 3.551502582926789
- length: 0.17408
  friction: 0.5
  offset: 0.009717363651187968
  tilt_deg: 5.046090784197139
- length: 0.16806
  friction: 0.5
  offset: 0.005713927548496214
  tilt_deg: -7.919320464525282
- length: 0.0928
  friction: 0.5
  offset: -0.00492381428319188
  tilt_deg: 1.2979059108257749
- length: 0.18024
  friction: 0.5
  offset: -0.0027815627662848208
  tilt_deg: 0.6935838859641413
- length: 0.10467
  friction: 0.7
  offset: -0.00214990212735077
  tilt_deg: -0.5028502676858837
- length: 0.13242
  friction: 0.7
  offset: -0.00379587749113659
  tilt_deg: -1.026775692562195
- length: 0.08885
  friction: 0.7
  offset: -0.005343266638310393
  tilt_deg: -0.4652406543687748
- length: 0.13174
  friction: 0.7
  offset: -0.006153533907995142
  tilt_deg: -0.39100842049618384
- length: 0.19356
  friction: 0.7
  offset: -0.009329036975791764
  tilt_deg: -1.6134068451258445
---
name: heldout-rock-6
patches:
- length: 0.1521
  friction: 0.5
  offset: 0.00796325317327739
  tilt_deg: 5.977700849393906
- length: 0.17597
  friction: 0.5
  offset: 0.01901542998876605
  tilt_deg: 2.0106794310418197
- length: 0.12277
  friction: 0.5
  offset: 0.018110966714358637
  tilt_deg: -3.7221187193062715
- length: 0.18355
  friction: 0.5
  offset: 0.005851529249086447
  tilt_deg: -5.146666405745385
- length: 0.1358
  friction: 0.5
  offset: -0.005157096590971278
  tilt_deg: -2.312998788536039
- length: 0.12786
  friction: 0.5
  offset: -0.004698104486764119
  tilt_deg: 2.8669354184353457
- length: 0.19653
  friction: 0.35
  offset: -0.0029275867513151787
  tilt_deg: -0.8343490562521222
- length: 0.18449
  friction: 0.35
  offset: -0.014754544144348968
  tilt_deg: -6.430038773105745
- length: 0.11096
  friction: 0.35
  offset: -0.02041404499696461
  tilt_deg: 4.879590914662261
- length: 0.09039
  friction: 0.35
  offset: -0.015948769992003457
  tilt_deg: -0.3437222211691226
- length: 0.16978
  friction: 0.35
  offset: -0.015251124678705017
  tilt_deg: 0.6538394946354579
- length: 0.10177
  friction: 0.8
  offset: -0.016211104950805477
  tilt_deg: -2.170714032276865
- length: 0.10497
  friction: 0.8
  offset: -0.014935599888402713
  tilt_deg: 3.493629285331841
- length: 0.08262
  friction: 0.8
  offset: -0.008397024882930391
  tilt_deg: 4.614591600957199
- length: 0.12778
  friction: 0.8
  offset: -0.0010146432324771876
  tilt_deg: 3.625413276164257
- length: 0.12692
  friction: 0.8
  offset: 0.003969613007023242
  tilt_deg: 0.8451887375523571
- length: 0.1562
  friction: 0.8
  offset: 0.0021422192013804994
  tilt_deg: -2.026574689277076
- length: 0.10779
  friction: 0.8
  offset: 0.0006616482288738562
  tilt_deg: 1.3637103770620438
- length: 0.18253
  friction: 0.35
  offset: 0.007253708547075944
  tilt_deg: 3.3292473453760367
- length: 0.101
  friction: 0.35
  offset: 0.01930474165436496
  tilt_deg: 7.604285044534022
- length: 0.19
  friction: 0.35
  offset: 0.021518890505609234
  tilt_deg: -2.728732618552502
- length: 0.16525
  friction: 0.35
  offset: 0.012428877082179532
  tilt_deg: -3.1604051916935263
---
name: heldout-rock-7
patches:
- length: 0.17792
  friction: 0.2
  offset: 0.002531201686935229
  tilt_deg: 1.6298117732441872
- length: 0.15066
  friction: 0.2
  offset: 0.0027561025502036156
  tilt_deg: -1.7536179435833703
- length: 0.10371
  friction: 0.2
  offset: -0.010461512893108184
  tilt_deg: -11.882809670205567
- length: 0.17797
  friction: 0.2
  offset: -0.00583308897282072
  tilt_deg: 9.90585466133695
- length: 0.14716
  friction: 0.2
  offset: 0.020190094315284707
  tilt_deg: 8.108746395171634
- length: 0.15269
  friction: 0.2
  offset: 0.02153519616245473
  tilt_deg: -6.825714436554479
- length: 0.12033
  friction: 0.35
  offset: 0.009348174476193547
  tilt_deg: -2.9008086903834847
- length: 0.16669
  friction: 0.35
  offset: 0.0014676356722223925
  tilt_deg: -3.3179632921573226
- length: 0.09613
  friction: 0.35
  offset: -0.003665863424798292
  tilt_deg: -0.35956349200752175
- length: 0.10239
  friction: 0.35
  offset: -0.0008778197433606909
  tilt_deg: 3.4536834678571458
- length: 0.19072
  friction: 0.35
  offset: 0.00831449244468934
  tilt_deg: 3.661689895251265
- length: 0.15482
  friction: 0.35
  offset: 0.007995560871232118
  tilt_deg: -4.742124233831761
- length: 0.15289
  friction: 0.2
  offset: 0.004459952658062257
  tilt_deg: 2.1620044123406723
- length: 0.13057
  friction: 0.2
  offset: 0.006605943973570504
  tilt_deg: -0.649381236522444
- length: 0.12061
  friction: 0.2
  offset: 0.0011261390578778622
  tilt_deg: -4.494086117752143
- length: 0.14986
  friction: 0.2
  offset: 0.0004631874579621763
  tilt_deg: 3.1143547471255393
- length: 0.16286
  friction: 0.2
  offset: 0.00741583362382757
  tilt_deg: 2.0225977806336255
- length: 0.1657
  friction: 0.7
  offset: 0.00996884909324566
  tilt_deg: -0.22319228330386157
- length: 0.08311
  friction: 0.7
  offset: 0.0059816107847276406
  tilt_deg: -5.039553067868852
- length: 0.17533
  friction: 0.7
  offset: 0.0047075424565564865
  tilt_deg: 1.5619424487038738
- length: 0.19249
  friction: 0.7
  offset: 0.017653384644075978
  tilt_deg: 6.258746795968464
---
name: heldout-rock-8
patches:
- length: 0.17757
  friction: 0.35
  offset: 0.015225748820509876
  tilt_deg: 9.731003383062639
- length: 0.19798
  friction: 0.35
  offset: 0.028054348566862553
  tilt_deg: -1.387207664964689
- length: 0.08273
  friction: 0.35
  offset: 0.02020563638520662
  tilt_deg: -7.507838920075041
- length: 0.10268
  friction: 0.35
  offset: 0.006595001007274785
  tilt_deg: -9.030061951950506
- length: 0.18148
  friction: 0.35
  offset: 0.003337616865773509
  tilt_deg: 3.092058018817244
- length: 0.12967
  friction: 0.35
  offset: 0.01268582401203577
  tilt_deg: 3.9233201931564765
- length: 0.17662
  friction: 0.2
  offset: 0.013437792788512318
  tilt_deg: -2.3956377047724087
- length: 0.11044
  friction: 0.2
  offset: -0.002135058978730517
  tilt_deg: -12.139832036776717
- length: 0.10749
  friction: 0.2
  offset: -0.010578524439812585
  tilt_deg: 3.6567926515832943
- length: 0.11156
  friction: 0.2
  offset: -0.009598717066191538
  tilt_deg: -2.5201158340620546
- length: 0.09362
  friction: 0.2
  offset: -0.007590264205008351
  tilt_deg: 5.446865586453048
- length: 0.10908
  friction: 0.2
  offset: -0.006527760319884148
  tilt_deg: -3.568201023365525
- length: 0.088
  friction: 0.2
  offset: -0.013478225606277084
  tilt_deg: -4.6120731298897395
- length: 0.08412
  friction: 0.35
  offset: -0.01138953415643779
  tilt_deg: 7.63503257660982
- length: 0.10479
  friction: 0.35
  offset: -0.0031045758958601006
  tilt_deg: 2.891888130146248
- length: 0.13439
  friction: 0.35
  offset: -0.008385361448365124
  tilt_deg: -6.728566542280518
- length: 0.10238
  friction: 0.35
  offset: -0.01693626511741087
  tilt_deg: -0.6976543171294715
- length: 0.17803
  friction: 0.35
  offset: -0.01957459343923928
  tilt_deg: -1.296755321155716
- length: 0.13637
  friction: 0.35
  offset: -0.01502644174251753
  tilt_deg: 5.498062033847594
- length: 0.16192
  friction: 0.2
  offset: -0.012279930341671757
  tilt_deg: -2.699048844930191
- length: 0.0803
  friction: 0.2
  offset: -0.013874878623333807
  tilt_deg: 3.167205145314668
- length: 0.10636
  friction: 0.2
  offset: -0.008375403448646183
  tilt_deg: 3.527011445941992
- length: 0.08245
  friction: 0.2
  offset: 0.0003817810598723088
  tilt_deg: 7.571050864558326
- length: 0.18698
  friction: 0.2
  offset: -0.0024507645791912586
  tilt_deg: -5.080650155180088
---
name: heldout-rock-9
patches:
- length: 0.11923
  friction: 0.7
  offset: 0.003460419459371825
  tilt_deg: 3.322069980057054
- length: 0.1791
  friction: 0.7
  offset: 0.013153927300124962
  tilt_deg: 3.9816257771647146
- length: 0.13976
  friction: 0.7
  offset: 0.013324994531719623
  tilt_deg: -4.957940466811888
- length: 0.19184
  friction: 0.7
  offset: 0.008912395161703397
  tilt_deg: 0.9851500559815539
- length: 0.11262
  friction: 0.7
  offset: 0.008855917073530084
  tilt_deg: -1.7352331344479501
- length: 0.17141
  friction: 0.7
  offset: -0.0019716132754421015
  tilt_deg: -6.075151653141458
- length: 0.11871
  friction: 0.2
  offset: -0.009547569808359309
  tilt_deg: 1.4917122898134152
- length: 0.16838
  friction: 0.2
  offset: -0.011092142957002223
  tilt_deg: -2.102134024422559
- length: 0.19251
  friction: 0.2
  offset: -0.012722014812047622
  tilt_deg: 0.8692215318441807
- length: 0.14251
  friction: 0.2
  offset: -0.003189471291043723
  tilt_deg: 6.4632341126628186
- length: 0.10576
  friction: 0.2
  offset: 0.0008774745873888464
  tilt_deg: -4.331410964637892
- length: 0.18224
  friction: 0.8
  offset: -0.0051260300679568886
  tilt_deg: -1.256308057203589
- length: 0.14554
  friction: 0.8
  offset: -0.011769351070027734
  tilt_deg: -3.652336585810404
- length: 0.15392
  friction: 0.8
  offset: -0.023959437057164697
  tilt_deg: -5.599301876838073
- length: 0.15621
  friction: 0.8
  offset: -0.028513250774105874
  tilt_deg: 2.1932186104223756
- length: 0.10991
  friction: 0.8
  offset: -0.031601213917566796
  tilt_deg: -6.312471611760419
- length: 0.15308
  friction: 0.8
  offset: -0.03126343685447001
  tilt_deg: 4.792366162454187
- length: 0.11773
  friction: 0.7
  offset: -0.020907768900267437
  tilt_deg: 3.8279908185709366
- length: 0.08756
  friction: 0.7
  offset: -0.018257786705585085
  tilt_deg: -1.6860768622542008
- length: 0.11298
  friction: 0.7
  offset: -0.015773879052286957
  tilt_deg: 3.820759181372254
- length: 0.13332
  friction: 0.7
  offset: -0.007001189163812687
  tilt_deg: 4.2896406910503355
- length: 0.10902
  friction: 0.7
  offset: -0.006714399449216611
  tilt_deg: -4.94186528768883
---
name: heldout-rock-10
patches:
- length: 0.1443
  friction: 0.7
  offset: -0.0031925900326274705
  tilt_deg: -2.5336477801204276
- length: 0.18186
  friction: 0.7
  offset: -0.011550781628281355
  tilt_deg: -3.2513955834286876
- length: 0.14779
  friction: 0.7
  offset: -0.018579839878938458
  tilt_deg: -1.444557545339113
- length: 0.11134
  friction: 0.7
  offset: -0.024073659256104885
  tilt_deg: -3.7311003224754065
- length: 0.19893
  friction: 0.7
  offset: -0.016779076925168626
  tilt_deg: 6.268075215956456
- length: 0.16517
  friction: 0.7
  offset: 0.003557861555870208
  tilt_deg: 6.501795257478142
- length: 0.10033
  friction: 0.2
  offset: 0.019471011254322105
  tilt_deg: 7.384117707165431
- length: 0.09317
  friction: 0.2
  offset: 0.017892009544096435
  tilt_deg: -9.840041069534223
- length: 0.12897
  friction: 0.2
  offset: 0.007345972085777368
  tilt_deg: -2.189899727453588
- length: 0.0907
  friction: 0.2
  offset: 0.005064897515311839
  tilt_deg: 0.2334836707581842
- length: 0.16579
  friction: 0.2
  offset: 0.008306054868909962
  tilt_deg: 2.1115484312115096
- length: 0.1657
  friction: 0.2
  offset: 0.017034503978923587
  tilt_deg: 3.916486155527137
- length: 0.09599
  friction: 0.5
  offset: 0.017335352538105822
  tilt_deg: -6.38555307262082
- length: 0.19685
  friction: 0.5
  offset: 0.004301763740981386
  tilt_deg: -4.451471594463037
- length: 0.17593
  friction: 0.5
  offset: -0.0002688799419003824
  tilt_deg: 2.0129403881376673
- length: 0.15321
  friction: 0.5
  offset: 0.00672437779456923
  tilt_deg: 2.915605749683927
- length: 0.17438
  friction: 0.5
  offset: 0.007277411060350076
  tilt_deg: -2.1993606002061457
- length: 0.18533
  friction: 0.35
  offset: -0.0022082269481845003
  tilt_deg: -3.789108757216916
- length: 0.12107
  friction: 0.35
  offset: -0.012866965920313694
  tilt_deg: -4.2717440623072385
- length: 0.17577
  friction: 0.35
  offset: -0.016624438480105315
  tilt_deg: 0.49817152517178204
- length: 0.14295
  friction: 0.35
  offset: -0.014780402879808729
  tilt_deg: 0.8655871591425539
---
name: heldout-rock-11
patches:
- length: 0.1476
  friction: 0.35
  offset: -0.00834307911711471
  tilt_deg: -6.449895314431493
- length: 0.09234
  friction: 0.35
  offset: -0.011605275331813537
  tilt_deg: 6.279975015326564
- length: 0.19789
  friction: 0.35
  offset: 0.004802183050870583
  tilt_deg: 6.530419292377592
- length: 0.08372
  friction: 0.35
  offset: 0.020100525101160886
  tilt_deg: 5.420120200635004
- length: 0.16055
  friction: 0.35
  offset: 0.016256800568254993
  tilt_deg: -5.560732485221581
- length: 0.10983
  friction: 0.35
  offset: 0.008921748042606962
  tilt_deg: 0.5012546755699592
- length: 0.15264
  friction: 0.35
  offset: 0.009698106489454267
  tilt_deg: 0.2221550659679576
- length: 0.09649
  friction: 0.5
  offset: 0.003788907178989339
  tilt_deg: -7.328965906885072
- length: 0.15754
  friction: 0.5
  offset: -0.001368509744425417
  tilt_deg: 0.7620334892372643
- length: 0.12059
  friction: 0.5
  offset: 0.0019600950151917105
  tilt_deg: 2.1664118335010842
- length: 0.09268
  friction: 0.5
  offset: -0.0007393663504232477
  tilt_deg: -6.134283532012352
- length: 0.19902
  friction: 0.5
  offset: -0.005784770421537939
  tilt_deg: -0.03744878475809817
- length: 0.1394
  friction: 0.35
  offset: -0.008409500809026492
  tilt_deg: -2.1032075393418608
- length: 0.09947
  friction: 0.35
  offset: -0.005237791933231186
  tilt_deg: 6.573696659707861
- length: 0.08327
  friction: 0.35
  offset: 0.0027325910848774084
  tilt_deg: 3.0782006249647638
- length: 0.17108
  friction: 0.35
  offset: 0.01319790465220772
  tilt_deg: 5.493206986934527
- length: 0.09043
  friction: 0.35
  offset: 0.016092279241841853
  tilt_deg: -6.725513939319357
- length: 0.09832
  friction: 0.35
  offset: 0.010471255555715743
  tilt_deg: -0.336904468109961
- length: 0.19795
  friction: 0.35
  offset: 0.001789112635848961
  tilt_deg: -4.847082467277164
- length: 0.16393
  friction: 0.7
  offset: 7.341997664944266e-05
  tilt_deg: 4.657387452097768
- length: 0.15756
  friction: 0.7
  offset: 0.008587691303320134
  tilt_deg: 1.335706553619438
- length: 0.138
  friction: 0.7
  offset: 0.008240995458361355
  tilt_deg: -1.8125869231713778
- length: 0.17192
  friction: 0.7
  offset: 0.002715618456683794
  tilt_deg: -2.226316568046281
---
name: heldout-rock-12
patches:
- length: 0.17368
  friction: 0.7
  offset: 0.002596431141364651
  tilt_deg: 1.712577620052927
- length: 0.13925
  friction: 0.7
  offset: 0.0039600906363269515
  tilt_deg: -1.0143660002582306
- length: 0.09584
  friction: 0.7
  offset: 0.010808405454774697
  tilt_deg: 9.572129300679416
- length: 0.16791
  friction: 0.7
  offset: 0.009793048718820417
  tilt_deg: -6.18381934589023
- length: 0.15697
  friction: 0.7
  offset: -0.0011575236936972944
  tilt_deg: -1.353303463565077
- length: 0.11705
  friction: 0.7
  offset: -0.010418303228486437
  tilt_deg: -7.212741998021349
- length: 0.18135
  friction: 0.35
  offset: -0.011622978986438433
  tilt_deg: 3.912813694055301
- length: 0.14331
  friction: 0.35
  offset: -0.007129604089993064
  tilt_deg: -1.36594798089302
- length: 0.11632
  friction: 0.35
  offset: 0.0016297885757854437
  tilt_deg: 10.20320302619227
- length: 0.10044
  friction: 0.35
  offset: 0.024092638468697365
  tilt_deg: 13.433210998279442
- length: 0.18654
  friction: 0.35
  offset: 0.027206873219365
  tilt_deg: -5.438971813003821
- length: 0.16552
  friction: 0.35
  offset: 0.009398340382269455
  tilt_deg: -6.157092731107018
- length: 0.08903
  friction: 0.5
  offset: -0.0004511061150821366
  tilt_deg: -1.1859510173242203
- length: 0.15614
  friction: 0.5
  offset: 0.002734876405406473
  tilt_deg: 3.0117421072342325
- length: 0.12847
  friction: 0.5
  offset: 0.005215485097329627
  tilt_deg: -1.4508471924662234
- length: 0.09192
  friction: 0.5
  offset: -0.0015684770497253206
  tilt_deg: -6.402230662268919
- length: 0.09889
  friction: 0.5
  offset: -0.009976668666472744
  tilt_deg: -3.7619340957853664
- length: 0.08639
  friction: 0.5
  offset: -0.008160082883237081
  tilt_deg: 6.6914681783577965
- length: 0.11145
  friction: 0.5
  offset: -0.007207655064587746
  tilt_deg: -4.223632777195783
- length: 0.19559
  friction: 0.35
  offset: -0.006963317054061901
  tilt_deg: 2.552517566772613
- length: 0.09175
  friction: 0.35
  offset: -0.008123549442851753
  tilt_deg: -6.861078719128243
- length: 0.12753
  friction: 0.35
  offset: -0.01375693202312751
  tilt_deg: -0.10199783631119878
- length: 0.15508
  friction: 0.35
  offset: -0.00479472242026111
  tilt_deg: 6.675849843499507
---
name: heldout-rock-13
patches:
- length: 0.08948
  friction: 0.2
  offset: -0.00048014646773655476
  tilt_deg: -0.6148705869505402
- length: 0.16545
  friction: 0.2
  offset: 0.00619249402179752
  tilt_deg: 4.941768032127545
- length: 0.14838
  friction: 0.2
  offset: 0.010173307288238127
  tilt_deg: -2.448174792060693
- length: 0.13952
  friction: 0.2
  offset: -0.0023139613771382284
  tilt_deg: -7.605909849298473
- length: 0.16951
  friction: 0.2
  offset: -0.016156067244233952
  tilt_deg: -3.057293953283405
- length: 0.19334
  friction: 0.2
  offset: -0.019881311147005032
  tilt_deg: 0.47507347695896884
- length: 0.16576
  friction: 0.8
  offset: -0.013834728653071
  tilt_deg: 3.621103166263933
- length: 0.1528
  friction: 0.8
  offset: -0.012365013269359864
  tilt_deg: -2.8289654108559494
- length: 0.19841
  friction: 0.8
  offset: -0.012040400570721319
  tilt_deg: 2.366555100820347
- length: 0.14008
  friction: 0.8
  offset: -0.0029473611173639917
  tilt_deg: 4.077697126756985
- length: 0.08469
  friction: 0.8
  offset: 0.001135560481178743
  tilt_deg: -1.2313821567912047
- length: 0.11329
  friction: 0.2
  offset: 0.0006752509151028509
  tilt_deg: 0.4550546321233172
- length: 0.10192
  friction: 0.2
  offset: 0.005282635012630495
  tilt_deg: 4.664053444664961
- length: 0.16838
  friction: 0.2
  offset: 0.01461279605986442
  tilt_deg: 3.5158595151053382
- length: 0.1665
  friction: 0.2
  offset: 0.003598514502395681
  tilt_deg: -11.003178748257827
- length: 0.14954
  friction: 0.2
  offset: -0.017778969016447918
  tilt_deg: -3.971099154569006
- length: 0.08368
  friction: 0.2
  offset: -0.013042865399196786
  tilt_deg: 13.346779331756318
- length: 0.13269
  friction: 0.35
  offset: -0.00830129684486611
  tilt_deg: -4.468756886271877
- length: 0.14256
  friction: 0.35
  offset: -0.0050443176779440616
  tilt_deg: 6.75435970761329
- length: 0.11273
  friction: 0.35
  offset: 0.003541449261520038
  tilt_deg: 0.14609621352606114
- length: 0.14104
  friction: 0.35
  offset: 0.00014251810103723317
  tilt_deg: -2.8759025584072297
- length: 0.10619
  friction: 0.35
  offset: 0.0016132674701866256
  tilt_deg: 5.394062274236809
---
name: heldout-rock-14
patches:
- length: 0.15028
  friction: 0.5
  offset: 0.0006009480558588406
  tilt_deg: 0.45822535548094806
- length: 0.14137
  friction: 0.5
  offset: -0.0019938978008879316
  tilt_deg: -2.5886806810972023
- length: 0.1577
  friction: 0.5
  offset: -0.0014521243030111994
  tilt_deg: 2.713844878170947
- length: 0.171
  friction: 0.5
  offset: 0.009597745007704231
  tilt_deg: 4.888269160274417
- length: 0.14307
  friction: 0.5
  offset: 0.014852530809829682
  tilt_deg: -1.6475081645637797
- length: 0.14396
  friction: 0.5
  offset: 0.004991268262359153
  tilt_deg: -6.187582341758262
- length: 0.13247
  friction: 0.35
  offset: -0.004781267743704076
  tilt_deg: -1.702576101309247
- length: 0.16527
  friction: 0.35
  offset: -0.006426099862225301
  tilt_deg: 0.22461788418828574
- length: 0.15451
  friction: 0.35
  offset: -0.003062827146908114
  tilt_deg: 2.252930944908917
- length: 0.10401
  friction: 0.35
  offset: 0.0014274033857256331
  tilt_deg: 1.59811097540804
- length: 0.15324
  friction: 0.35
  offset: 0.004392786065112829
  tilt_deg: 1.1323583107192978
- length: 0.1656
  friction: 0.7
  offset: 0.01104772854367737
  tilt_deg: 3.5525362146615724
- length: 0.1619
  friction: 0.7
  offset: 0.014937803655290644
  tilt_deg: -0.8849529630688625
- length: 0.1969
  friction: 0.7
  offset: 0.010878358107380384
  tilt_deg: -1.634360615469369
- length: 0.1636
  friction: 0.7
  offset: 0.007670652569862251
  tilt_deg: -0.2792341168955211
- length: 0.14082
  friction: 0.7
  offset: 0.007000204137448167
  tilt_deg: -0.2211654113404774
- length: 0.11684
  friction: 0.8
  offset: 0.008742047878906506
  tilt_deg: 1.9741008508790852
- length: 0.19034
  friction: 0.8
  offset: 0.010954476786556193
  tilt_deg: 0.11968260378470238
- length: 0.10604
  friction: 0.8
  offset: 0.0164275644244188
  tilt_deg: 5.680944463842772
- length: 0.11074
  friction: 0.8
  offset: 0.01479718567734846
  tilt_deg: -7.108122732840102
- length: 0.10324
  friction: 0.8
  offset: 0.008950835259290631
  tilt_deg: 1.1745202521107256
---
name: heldout-rock-15
patches:
- length: 0.15285
  friction: 0.5
  offset: 0.003756576004730992
  tilt_deg: 2.814038051175377
- length: 0.08366
  friction: 0.5
  offset: 0.007340754668477874
  tilt_deg: -0.2361363641352191
- length: 0.16326
  friction: 0.5
  offset: -0.0021838620600719404
  tilt_deg: -6.535789738953687
- length: 0.1108
  friction: 0.5
  offset: -0.009919089881761194
  tilt_deg: 1.6718501196011757
- length: 0.1663
  friction: 0.5
  offset: 0.00023304912568959842
  tilt_deg: 5.860747454669093
- length: 0.15176
  friction: 0.5
  offset: 0.007524307856415648
  tilt_deg: -0.939156436053261
- length: 0.18121
  friction: 0.35
  offset: 0.01189206613705495
  tilt_deg: 3.544103668348406
- length: 0.15838
  friction: 0.35
  offset: 0.014876609533486462
  tilt_deg: -1.9000728033622496
- length: 0.11133
  friction: 0.35
  offset: 0.011768784176098635
  tilt_deg: -0.49479283937848006
- length: 0.17547
  friction: 0.35
  offset: 0.008536395124329473
  tilt_deg: -1.7964011900787653
- length: 0.19873
  friction: 0.35
  offset: 0.013251054965247762
  tilt_deg: 4.297153312638133
- length: 0.11082
  friction: 0.5
  offset: 0.015050686091113406
  tilt_deg: -5.839250996313778
- length: 0.16026
  friction: 0.5
  offset: 0.008295068782454023
  tilt_deg: -0.7785692594911919
- length: 0.10748
  friction: 0.5
  offset: 0.004762539388369709
  tilt_deg: -2.603499363162982
- length: 0.16426
  friction: 0.5
  offset: 0.0014994709832967146
  tilt_deg: -0.5716554192090525
- length: 0.14649
  friction: 0.5
  offset: 7.036411214803365e-05
  tilt_deg: -0.47688399271516796
- length: 0.16616
  friction: 0.5
  offset: -0.0025147249463447867
  tilt_deg: -1.362099118562636
- length: 0.16158
  friction: 0.8
  offset: -0.0005402258900412942
  tilt_deg: 2.7990458336904664
- length: 0.14028
  friction: 0.8
  offset: 0.012095672450124417
  tilt_deg: 7.0594209625545234
- length: 0.16102
  friction: 0.8
  offset: 0.008313305515366286
  tilt_deg: -8.803278455607998
- length: 0.11851
  friction: 0.8
  offset: -0.005025675091833875
  tilt_deg: -0.8418087206829354
